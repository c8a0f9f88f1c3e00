"""The build backend of the Python package (pyproject.toml): maturin's, after installing MuJoCo's
library into third_party/mujoco/lib with scripts/install-mujoco.sh, as `make` does before cargo
(the extension links it and carries an rpath to it, as the command line does)."""

import subprocess

from maturin import (  # noqa: F401 (the hooks this backend passes on unchanged)
    build_sdist,
    get_requires_for_build_editable,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)
import maturin


def _install_mujoco() -> None:
    subprocess.run(["bash", "scripts/install-mujoco.sh"], check=True)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _install_mujoco()
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _install_mujoco()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)
