"""Which control law a tick runs: ``controller_law`` and the deprecated ``weighting``.

:func:`law_in_effect` decides it (or why the two contradict each other), :func:`law_cross_check`
is the parameters' cross-check, :func:`reachable_laws` what the warm-up must cover
(docs/nodes.md, idic_controller). ROS-free.
"""

from __future__ import annotations

from ddarm_idic.core.controller import WEIGHTINGS
from ddarm_idic.core.laws import DEFAULT_LAW, LAW_WEIGHTING


def law_in_effect(controller_law: str, weighting: str):
    """(law, None): the law a tick runs for these two parameters; (None, reason) if they
    contradict each other.

    ``controller_law`` chooses the law (and with it the metric W, :data:`LAW_WEIGHTING`).
    ``weighting`` is the older, deprecated way: empty or the law's own metric changes
    nothing; ``identity`` with the default law (``idic``) is the older spelling of
    ``identity_weighting`` (what ``weighting: identity`` always meant); any other metric
    contradicts the law (``projected_osc`` and ``no_null_control`` have no W = I form,
    ``identity_weighting`` no W = H form).
    """
    if weighting in ("", LAW_WEIGHTING.get(controller_law)):
        return controller_law, None
    if controller_law == DEFAULT_LAW and weighting == "identity":
        return "identity_weighting", None
    metric = "W = H" if LAW_WEIGHTING.get(controller_law) == "inertia" else "W = I"
    return None, (
        f"weighting: '{weighting}' contradicts controller_law '{controller_law}' (a {metric} law); "
        "leave weighting empty (deprecated: controller_law chooses the law and its W)")


def law_cross_check(values: dict):
    """The cross-parameter check of controller_law and weighting (None: consistent)."""
    if "controller_law" not in values or "weighting" not in values:
        return None
    return law_in_effect(values["controller_law"], values["weighting"])[1]


def reachable_laws(controller_law: str) -> list:
    """The laws a node started with ``controller_law`` can run: the law itself and those the
    deprecated ``weighting`` may switch to at runtime (what the warm-up must cover)."""
    laws = [controller_law]
    for weighting in WEIGHTINGS:
        law, _ = law_in_effect(controller_law, weighting)
        if law is not None and law not in laws:
            laws.append(law)
    return laws
