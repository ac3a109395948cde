"""The shard split: every scene in exactly one shard, deterministic, balanced by cost, stable when scenes are added."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

from crosscheck.shard import (
    SCENE_OVERHEAD,
    SLACK,
    TRIANGLE_WEIGHT,
    Shard,
    ShardError,
    assign,
    estimated_cost,
    measured_seconds,
    parse_shard,
    scene_costs,
    select,
)
from scenes.loader import library_paths, load_scene, scene_ids

LIBRARY = library_paths()


@pytest.fixture(scope="module")
def library_costs() -> dict[str, float]:
    ids = scene_ids(LIBRARY, [load_scene(p).stage for p in LIBRARY])
    return scene_costs(ids, [estimated_cost(load_scene(p)) for p in LIBRARY])


@pytest.mark.parametrize(("text", "shard"), [("1/1", Shard(1, 1)), ("2/3", Shard(2, 3)), ("10/10", Shard(10, 10))])
def test_parse_shard(text: str, shard: Shard) -> None:
    assert parse_shard(text) == shard
    assert str(shard) == text


@pytest.mark.parametrize(
    ("text", "message"),
    [("3", "expected K/N"), ("a/3", "expected K/N"), ("0/3", "between 1 and N"), ("4/3", "between 1 and N"),
     ("1/0", "between 1 and N"), ("-1/3", "expected K/N")],
)  # fmt: skip
def test_parse_shard_rejects(text: str, message: str) -> None:
    with pytest.raises(ShardError, match=message):
        parse_shard(text)


@pytest.mark.parametrize("count", [1, 2, 3, 4, 7])
def test_every_scene_in_exactly_one_shard_whatever_the_order(library_costs: dict[str, float], count: int) -> None:
    shards = assign(library_costs, count)
    assert set(shards) == set(library_costs) and set(shards.values()) <= set(range(count))
    shuffled = list(library_costs.items())
    random.Random(7).shuffle(shuffled)
    assert assign(dict(shuffled), count) == shards


@pytest.mark.parametrize("count", [2, 3, 4])
def test_shards_balanced_within_the_bound(library_costs: dict[str, float], count: int) -> None:
    shards = assign(library_costs, count)
    loads = [sum(c for k, c in library_costs.items() if shards[k] == s) for s in range(count)]
    mean = sum(loads) / count
    assert max(loads) <= (1 + SLACK) * mean
    # Pure rendezvous hashing (each scene on its first choice) is beyond it on the library from three shards on:
    # the bound matters.
    first_choice = assign(library_costs, count, slack=1e9)
    plain = [sum(c for k, c in library_costs.items() if first_choice[k] == s) for s in range(count)]
    assert max(loads) <= max(plain)
    if count >= 3:
        assert max(plain) > (1 + SLACK) * mean


@pytest.mark.parametrize("count", [2, 3, 4])
def test_adding_a_scene_moves_few_others(library_costs: dict[str, float], count: int) -> None:
    before = assign(library_costs, count)
    median = sorted(library_costs.values())[len(library_costs) // 2]
    for name, cost in (("new/small", SCENE_OVERHEAD), ("new/median", median)):
        after = assign({**library_costs, name: cost}, count)
        moved = sum(1 for k in before if after[k] != before[k])
        # Greedy longest-first would move about a third of them (see crosscheck/shard.py).
        assert moved <= 0.1 * len(before), (name, moved)


def test_estimated_cost_counts_pixels_triangles_and_mesh_faces(tmp_path: Path) -> None:
    (tmp_path / "two.off").write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
    scene_file = tmp_path / "m.toml"
    scene_file.write_text(
        '[scene]\nname = "m"\nstage = "mesh"\nsize = [40, 30]\n\n[[meshes]]\nfile = "two.off"\n\n'
        '[[meshes]]\nprocedural = "cube"\n'
    )
    # 1200 pixels; 2 faces from the file's header and the cube's 12 triangles.
    assert estimated_cost(load_scene(scene_file)) == 1200 + TRIANGLE_WEIGHT * 14 + SCENE_OVERHEAD
    lines = Path("scenes/lines/axis_and_diagonal.toml")
    assert estimated_cost(load_scene(lines)) == 40 * 40 + TRIANGLE_WEIGHT * 4 + SCENE_OVERHEAD


def test_measured_costs_scaled_into_the_estimates_units() -> None:
    costs = scene_costs(["a", "b", "c"], [10.0, 20.0, 30.0], {"a": 1.0, "b": 4.0})
    # estimate / measured: 10 and 5, median 7.5; c unmeasured keeps its estimate.
    assert costs == {"a": 7.5, "b": 30.0, "c": 30.0}


def test_measured_seconds_from_a_results_json(tmp_path: Path) -> None:
    document = {
        "scenes": [
            {"id": "lines/a", "seconds": 2.0, "candidate": {"timings": {"render": 9.0}}},
            {
                "id": "lines/b",
                "candidate": {"timings": {"render": 0.5}},
                "references": {"moderngl": {"timings": {"render": 0.25}}},
            },
            {"id": "lines/c", "candidate": {"error": "no timings"}},
        ]
    }
    (tmp_path / "results.json").write_text(json.dumps(document))
    assert measured_seconds(tmp_path) == {"lines/a": 2.0, "lines/b": 0.75}


@pytest.mark.parametrize(("content", "message"), [("{not json", "cannot read it"), ('{"x": 1}', "no 'scenes' list")])
def test_measured_seconds_bad_file_named(tmp_path: Path, content: str, message: str) -> None:
    path = tmp_path / "old.json"
    path.write_text(content)
    with pytest.raises(ShardError, match=f"--shard-costs {path}: {message}"):
        measured_seconds(path)


def test_select_keeps_the_selections_order_and_ids() -> None:
    paths = [p.resolve() for p in library_paths(["lines", "triangles"])]
    ids = scene_ids(paths, [load_scene(p).stage for p in paths])
    chosen = [select(paths, ids, Shard(k, 3)) for k in (1, 2, 3)]
    assert sorted(i for _, shard_ids, _ in chosen for i in shard_ids) == sorted(ids)
    for shard_paths, shard_ids, meta in chosen:
        assert [ids.index(i) for i in shard_ids] == sorted(ids.index(i) for i in shard_ids)
        assert [paths[ids.index(i)] for i in shard_ids] == list(shard_paths)
        assert meta["selection"] == ids and meta["scenes"] == list(shard_ids) and meta["count"] == 3
        assert meta["costs"] == "estimated"


@pytest.mark.parametrize("text", ["1/100000000", "1/99999999999999999999999", "99999999999999999999/3"])
def test_shard_counts_beyond_the_budget_are_refused(text: str) -> None:
    with pytest.raises(ShardError, match="at most 10000 shards"):
        parse_shard(text)
