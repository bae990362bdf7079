"""Atomic writes of pptc.records: a file at its final name is always complete."""
import json
import os
import stat

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest

from pptc.paper import records


def _tmp_files(d):
    return sorted(p.name for p in d.iterdir() if p.name.endswith(records.TMP_SUFFIX))


def test_atomic_path_renames_into_place_with_plain_permissions(tmp_path):
    final = tmp_path / "a.txt"
    with records.atomic_path(final) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith("a.txt.") and tmp.name.endswith(".tmp")
        tmp.write_text("whole")
        assert not final.exists()  # nothing at the final name until the block ends
    assert final.read_text() == "whole" and _tmp_files(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(final.stat().st_mode) == 0o666 & ~mask


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt])
def test_atomic_path_keeps_the_old_file_when_interrupted(tmp_path, exc):
    final = tmp_path / "a.json"
    final.write_text('{"old": true}')
    with pytest.raises(exc):
        with records.atomic_path(final) as tmp:
            tmp.write_text('{"new": tr')  # half written
            raise exc
    assert json.loads(final.read_text()) == {"old": True}
    assert _tmp_files(tmp_path) == []


def test_write_json_text_and_figure_are_atomic(tmp_path):
    records.write_json(tmp_path / "r.json", {"x": float("nan"), "y": [1, 2]})
    assert json.loads((tmp_path / "r.json").read_text()) == {"x": None, "y": [1, 2]}
    records.write_text(tmp_path / "t.md", "| a |\n")
    assert (tmp_path / "t.md").read_text() == "| a |\n"
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    records.save_figure(fig, tmp_path / "f.png", dpi=20)
    records.save_figure(fig, tmp_path / "f.pdf")
    plt.close(fig)
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "f.pdf").read_bytes()[:5] == b"%PDF-"
    assert _tmp_files(tmp_path) == []


def test_write_fig1_csv_interrupted_leaves_nothing(tmp_path, monkeypatch):
    def boom(*a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(records, "_fmt", boom)
    with pytest.raises(KeyboardInterrupt):
        records.write_fig1_csv(tmp_path / "fig1.csv")
    assert list(tmp_path.iterdir()) == []
