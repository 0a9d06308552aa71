"""`workbench sweep`: parameter studies over settings x scenes x seeds, on Dask.

- `executor`: the one executor (Dask distributed, or inline) that sweeps and benchmarks use;
- `table`: run keys, per-run seeds and the CSV run table (append as runs finish, dedup);
- `runs`: one run (a setting on a scene with a seed) through the API -> one row;
- `grid`: `--grid` axes, typed and validated as `--param` is;
- `engine`: run specs into the table, skipping done keys, with a progress bar;
- `search`: the Optuna search (study on disk, resumable, joinable);
- `summary`: per-setting summaries, the best setting, results.md, plots, best-params.json.
"""
