"""The repository's data files as the package `workbench._assets` (setup.py maps this folder
there), so `importlib.resources` finds them in a wheel and in an editable install alike."""
