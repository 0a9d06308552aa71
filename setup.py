"""Packaging: the `workbench` packages, plus two top-level folders shipped inside them.

`assets/` (the UR3 model) and `scenes/` (the demo and the Table 1 point scenes) stay where the
repository layout wants them; the wheel and the editable install map them to the data packages
`workbench._assets` and `workbench._scenes`, where `workbench.resources` finds their files with
`importlib.resources`. Every file in them is shipped, new ones too (each sub-folder becomes a
data package). Everything else is in pyproject.toml.
"""

from setuptools import find_namespace_packages, setup

DATA_FOLDERS = {"workbench._assets": "assets", "workbench._scenes": "scenes"}

data_packages = [
    name
    for package, folder in DATA_FOLDERS.items()
    for name in (
        package,
        *(
            f"{package}.{sub}"
            for sub in find_namespace_packages(where=folder, exclude=["*__pycache__*"])
        ),
    )
]

# Namespace discovery, as pyproject's `packages.find` did: a sub-package needs no __init__.py.
code_packages = find_namespace_packages(
    include=["workbench", "workbench.*"], exclude=["*__pycache__*"]
)

setup(
    packages=[*code_packages, *data_packages],
    package_dir=DATA_FOLDERS,
    package_data={
        "": ["*.urdf", "*.json", "*.md"],  # data files beside the code, in any package
        **{name: ["*"] for name in data_packages},  # every file of assets/ and scenes/
    },
)
