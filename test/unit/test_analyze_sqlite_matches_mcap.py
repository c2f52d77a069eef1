"""An sqlite3 bag of a run analyses exactly like the MCAP bag of the same run."""

import json

from ddarm_idic.cli import analyze
from ddarm_idic.bag.core_bag import core_bags


def test_sqlite3_and_mcap_give_the_same_metrics(tmp_path_factory, capsys):
    bags = core_bags(tmp_path_factory.getbasetemp() / "shared")
    results = {}
    for storage, bag in bags.items():
        out = tmp_path_factory.mktemp(f"analysis_{storage}")
        assert analyze.main([str(bag), "--out", str(out), "--quiet"]) == 0
        results[storage] = json.loads((out / "metrics.json").read_text())
        assert (out / "fig3.png").is_file()
    mcap, lite = results["mcap"], results["sqlite3"]
    assert (mcap["storage"], lite["storage"]) == ("mcap", "sqlite3")
    for result in (mcap, lite):
        del result["bag"], result["storage"]
    assert lite == mcap
    assert mcap["contact_force"]["peak_normal_N"] > 0  # a real comparison, not two empty runs
    assert "tracking error before contact" in capsys.readouterr().out
