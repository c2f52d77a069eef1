"""The parameter tables of docs/nodes.md and docs/recording.md are the ones generated from the specs
(ddarm_idic/contract/): regenerating them changes nothing, every declared parameter of every node
has its row, and a table edited by hand is detected (``python -m ddarm_idic.contract.docs``
rewrites them)."""

import shutil
import subprocess
import sys

from conftest import REPO

from ddarm_idic.contract.catalogue import NODES, node_parameters
from ddarm_idic.contract.docs import TABLES, outdated
from ddarm_idic.contract.model import MODEL_PARAMETER_NAMES


def test_docs_tables_are_up_to_date():
    stale = outdated(REPO / "docs")
    assert not stale, (f"{[str(p) for p in stale]} out of date: run "
                       "python -m ddarm_idic.contract.docs")


def test_every_parameter_of_every_node_has_a_row():
    for node in NODES:
        text = (REPO / "docs" / TABLES[node]).read_text()
        start = text.index(f"<!-- parameters: {node} ")
        block = text[start:text.index(f"<!-- end of parameters: {node} -->", start)]
        for spec in node_parameters(node):
            if spec.name in MODEL_PARAMETER_NAMES and node != "simulator":
                assert f"`{spec.name}`" in block  # named in the sentence above the table
                continue
            assert f"| `{spec.name}` |" in block, (node, spec.name)


def test_a_hand_edited_table_is_reported(tmp_path):
    docs = tmp_path / "docs"
    shutil.copytree(REPO / "docs", docs)
    nodes_md = docs / "nodes.md"
    nodes_md.write_text(nodes_md.read_text().replace("| `alpha` | double | 0.8 |",
                                                     "| `alpha` | double | 0.7 |", 1))
    assert outdated(docs) == [nodes_md]
    assert outdated(docs, write=True) == [nodes_md]
    assert outdated(docs) == []  # rewritten from the specs
    assert nodes_md.read_text() == (REPO / "docs" / "nodes.md").read_text()


def test_the_check_command_exits_zero_on_the_repository():
    proc = subprocess.run([sys.executable, "-m", "ddarm_idic.contract.docs", "--check",
                           "--docs", str(REPO / "docs")],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
