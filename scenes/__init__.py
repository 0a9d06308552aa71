"""The example scenes as the package `workbench._scenes` (setup.py maps this folder there), so
`importlib.resources` finds them in a wheel and in an editable install alike."""
