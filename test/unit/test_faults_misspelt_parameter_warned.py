"""A params file with a misspelt parameter name: every node warns at start-up naming it (and
nothing else), and starts anyway with its defaults for that parameter."""

from conftest import CONFIG, wait_until

MISSPELT = {
    "simulator": "wall_stifness",
    "idic_controller": "Kd_gain",
    "trajectory": "raduis",
    "recorder": "report_perod",
}


def test_misspelt_names_are_reported(nodes, tmp_path):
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
                          *([f"-p", f"output:={tmp_path / 'bag'}"] if node == "recorder" else []))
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
