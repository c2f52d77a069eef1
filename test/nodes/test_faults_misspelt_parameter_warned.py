"""A params file with a misspelt parameter name: every node warns at start-up naming it (and
nothing else), and starts anyway with its defaults for that parameter."""

import yaml

from conftest import CONFIG, wait_until
from rclpy_peer import RosPeer

MISSPELT = {
    "simulator": "wall_stifness",
    "idic_controller": "Kd_gain",
    "trajectory": "raduis",
    "recorder": "report_perod",
}
#: the parameter each misspelling meant: it keeps the value of the params file (here the default)
MEANT = {"simulator": "wall_stiffness", "idic_controller": "Kd", "trajectory": "radius",
         "recorder": "report_period"}


def test_misspelt_names_are_reported(nodes, ros_env, tmp_path):
    # edited as text: a YAML round trip would unquote task_axes: ["x", "y"] (y is a bool)
    lines, section = [], None
    for line in CONFIG.read_text().splitlines():
        lines.append(line)
        if line and not line.startswith((" ", "#")):
            section = line.rstrip(":")
        elif line.strip() == "ros__parameters:" and section in MISSPELT:
            lines.append(f"    {MISSPELT[section]}: 1.0")
    params = tmp_path / "misspelt.yaml"
    params.write_text("\n".join(lines) + "\n")
    procs = {
        node: nodes.start(node, params_file=params,
                          *(["-p", f"output:={tmp_path / 'bag'}"] if node == "recorder" else []))
        for node in MISSPELT
    }
    for node, name in MISSPELT.items():
        expected = f"unknown parameter(s) ['{name}'] in the parameter overrides are ignored"
        assert wait_until(lambda: expected in nodes.log_text(procs[node]) or procs[node].poll() is not None,
                          timeout=60.0)
        assert expected in nodes.log_text(procs[node]), (
            node, nodes.log_text(procs[node]))
        assert procs[node].poll() is None, nodes.log_text(procs[node])
        warnings = [line for line in nodes.log_text(procs[node]).splitlines() if "unknown parameter" in line]
        assert len(warnings) == 1 and "WARN" in warnings[0], warnings
    config = yaml.safe_load(CONFIG.read_text())
    with RosPeer(ros_env) as peer:
        for node, name in MISSPELT.items():
            (meant,) = peer.get_parameters(node, [MEANT[node]])
            assert meant == config[node]["ros__parameters"][MEANT[node]], (node, meant)
            # not declared (the override is not taken): get_parameters answers nothing for it
            assert peer.get_parameters(node, [name]) == [], (node, name)
