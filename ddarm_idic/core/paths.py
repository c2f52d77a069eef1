"""Where the package's files are (``config/``, ``launch/``): the ament share folder when installed,
else the source tree. No numerical imports: bringup and the launch file's helpers need only the
paths, not Pinocchio or numba (docs/layout.md)."""

from __future__ import annotations

import sys
from pathlib import Path

PACKAGE_NAME = "ddarm_idic"


def package_share_directory() -> Path:
    """Where ``config/`` and ``launch/`` live: the ament share folder when installed, else the
    source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(PACKAGE_NAME))
    except Exception:  # not installed through ament (venv, source checkout)
        pass
    here = Path(__file__).resolve()
    candidates = [Path(sys.prefix) / "share" / PACKAGE_NAME]
    # colcon install without a sourced workspace:
    # <prefix>/lib/pythonX.Y/site-packages/ddarm_idic/core
    candidates += [parent / "share" / PACKAGE_NAME for parent in here.parents]
    for candidate in candidates:
        if (candidate / "config" / "ddarm2.urdf").is_file():
            return candidate
    return here.parents[2]  # source checkout / editable install: the repository


def default_urdf_path() -> Path:
    return package_share_directory() / "config" / "ddarm2.urdf"


def default_config_path() -> Path:
    return package_share_directory() / "config" / "ddarm_idic.yaml"
