"""`servicebot goto` argument errors and `servicebot map --from-scans` on a short route."""
from __future__ import annotations

import pytest

from servicebot.cli import main
from servicebot.commands.navigation import map_from_scans
from servicebot.skills.gridmap import GridMap


def test_unknown_location_lists_the_known_ones_and_exits_2(capsys):
    assert main(["goto", "kitchn", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "unknown location 'kitchn'" in err[0]
    for name in ("desk", "entrance", "home", "kitchen", "living room", "shelf", "table"):
        assert name in err[0]


@pytest.mark.sim
def test_map_from_scans_agrees_with_the_house_map(house, tmp_path):
    result = map_from_scans(house, tmp_path, route=("home", "entrance", "home"))
    assert result["legs_reached"] == 2 and result["collisions"] == 0
    assert result["agreement"] >= 0.9 and result["cells_compared"] > 5000
    written = GridMap.load(tmp_path / "map.yaml")
    assert written.shape == (280, 220) and written.resolution == 0.05
    assert (written.data == 100).sum() > 500 and (written.data == 0).sum() > 5000


def test_map_from_scans_is_a_form_of_the_map_command():
    from servicebot.cli import build_parser

    args = build_parser().parse_args(["map", "--from-scans", "--out", "somewhere", "--seed", "3"])
    assert args.from_scans and args.seed == 3 and str(args.out) == "somewhere"
