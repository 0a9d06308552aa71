"""Benchmarks (`workbench bench NAME`): each module `workbench.bench.<name>` has `run(args)`."""
