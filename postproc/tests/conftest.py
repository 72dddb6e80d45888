"""Test the wetcd_post of this source tree: the virtual environment may hold an editable install
of another checkout (a git worktree's .venv is often a link to the main tree's), which would
otherwise be imported when pytest runs from the repository root."""
import sys
from pathlib import Path

_here = str(Path(__file__).resolve().parents[1])
if _here not in sys.path:
    sys.path.insert(0, _here)

import re  # noqa: E402

import pytest  # noqa: E402

_UNIT = re.compile(r"\[[^\]]+\]$")


def unreadable(fig):
    """What makes a figure unreadable without the docs: a title that does not name the scene
    (``scene NAME: ...``, from wetcd_post.plots), or an axis label without a unit in brackets."""
    problems = []
    title = fig._suptitle.get_text() if fig._suptitle else (fig.axes[0].get_title() if fig.axes else "")
    if not title.startswith("scene"):
        problems.append(f"title {title!r} does not name the scene")
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        labels = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
        problems += [f"axis label {label!r} has no [unit]" for label in labels if label and not _UNIT.search(label)]
    return problems


@pytest.fixture(autouse=True)
def every_figure_is_readable(monkeypatch):
    """Every figure any postproc test draws is checked when it is saved (issue 17: plots readable
    without the docs)."""
    import matplotlib.figure

    saved = matplotlib.figure.Figure.savefig

    def checked(fig, *args, **kwargs):
        problems = unreadable(fig)
        assert not problems, problems
        return saved(fig, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", checked)
