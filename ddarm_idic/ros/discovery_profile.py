"""The Fast DDS discovery profile of the simulated setup (``config/fastdds_discovery.xml``).

``bringup`` and the launch file start several nodes at once on a small machine; a node that is
busy right after creating its DDS participant (the controller's warm-up) was sometimes discovered
only at Fast DDS's next periodic announcement, seconds later.  The profile shortens the
announcement period (it changes nothing else).  It is applied only where it can be and only when
the user has not chosen a profile: the RMW is Fast DDS (``RMW_IMPLEMENTATION`` unset, the Jazzy
default, or an ``rmw_fastrtps_*`` one) and neither ``FASTRTPS_DEFAULT_PROFILES_FILE`` nor
``FASTDDS_DEFAULT_PROFILES_FILE`` is set.  ``DDARM_IDIC_DISCOVERY_PROFILE=0`` turns it off.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional

PROFILE_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
USER_PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
SWITCH_VARIABLE = "DDARM_IDIC_DISCOVERY_PROFILE"


def profile_path() -> Path:
    # not at import: the launch file imports this
    from ddarm_idic.core.paths import package_share_directory

    return package_share_directory() / "config" / "fastdds_discovery.xml"


def discovery_profile(env: Mapping[str, str], path: Optional[str] = None) -> Optional[str]:
    """The profile file to set as ``FASTRTPS_DEFAULT_PROFILES_FILE`` for processes started with
    ``env``, or None when it does not apply (another RMW, the user's own profile, switched off,
    the package's file missing).  ``path``: the profile of an installed share folder (the launch
    file's), else this package's."""
    if env.get(SWITCH_VARIABLE, "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    rmw = env.get("RMW_IMPLEMENTATION", "").strip()
    if rmw and not rmw.startswith("rmw_fastrtps"):
        return None
    if any(env.get(name) for name in USER_PROFILE_VARIABLES):
        return None
    if path is not None:
        return str(path)
    default = profile_path()
    return str(default) if default.is_file() else None
