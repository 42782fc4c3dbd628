"""examples/python/dask_campaign.py: shards on a dask.distributed
LocalCluster merge into the single-process campaign (skipped when dask
is not installed)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import auvtrack as at

pytest.importorskip("distributed")


def _example(root):
    spec = importlib.util.spec_from_file_location("dask_campaign", root / "examples/python/dask_campaign.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


def _assert_same(merged, single):
    assert merged.summary_json == single.summary_json
    assert merged.runs_completed == single.runs_completed
    for name, col in single.runs.items():
        ours = merged.runs[name]
        if col.dtype.kind == "f":
            assert np.array_equal(ours, col, equal_nan=True), name
        else:
            assert list(ours) == list(col), name


def test_dask_shards_merge_into_the_single_process_campaign(root):
    merged = _example(root).campaign("paper-mc", runs=6, seed=3, shards=3, workers=2)
    _assert_same(merged, at.mc("paper-mc", runs=6, seed=3))


def test_a_user_controllers_dask_shards_merge_into_its_single_process_campaign(root):
    example = _example(root)
    merged = example.campaign("paper-mc", runs=4, seed=3, shards=2, workers=2,
                              controller=example.adrc_factory, compare=["adrc"])
    single = at.mc("paper-mc", runs=4, seed=3, controller=example.adrc_factory, compare=["adrc"])
    assert list(merged.summary["controllers"]) == ["python", "adrc"]
    _assert_same(merged, single)
