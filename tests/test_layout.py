"""rlstudy.layout: where a profile's runs and report live, and paths as shown.

Paths are shown relative to the working directory.
"""

from pathlib import Path

from rlstudy import layout
from rlstudy.layout import relative_path


def test_profile_layout():
    assert (layout.runs_root("full"), layout.profile_root("full")) == (Path("reports/runs"),
                                                                       Path("reports"))
    assert (layout.runs_root("smoke"), layout.profile_root("smoke")) == (
        Path("reports/profiles/smoke/runs"), Path("reports/profiles/smoke"))


def test_report_paths_are_shown_relative_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cwd = Path.cwd()
    assert relative_path(tmp_path / "reports/runs", cwd) == "reports/runs"
    outside = tmp_path.parent / "elsewhere"
    assert relative_path(outside, cwd) == str(outside.resolve())
