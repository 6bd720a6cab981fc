"""Package layout only (metadata is in pyproject.toml).

The committed generated C (``generated/``) and the thesis scenarios (``scenarios/``) stay at
the top of the repository, where users and ``autovoyage codegen`` find them, and travel in
the wheel as the data packages ``autovoyage.generated`` and ``autovoyage.scenarios``, read
through ``importlib.resources``.
"""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["autovoyage", "autovoyage.*"]), "autovoyage.generated",
              "autovoyage.scenarios"],
    package_dir={"autovoyage.generated": "generated", "autovoyage.scenarios": "scenarios"},
    package_data={"autovoyage": ["py.typed"], "autovoyage.generated": ["*.c", "*.h", "*.json"],
                  "autovoyage.scenarios": ["*.toml", "*.geojson"]},
)
