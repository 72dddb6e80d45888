"""The console command (issue 17, Ecosystem): `pip install ./postproc` gives `wetcd-post`, whose
verbs are those of `python -m wetcd_post`, each with its --help; plots carry units and the
scene's name."""
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from wetcd_post.__main__ import VERBS, _parser, main

POSTPROC = Path(__file__).resolve().parents[1]


def listed_verbs(help_text):
    """The verbs `--help` lists under VERB (four spaces in, then the verb)."""
    block = help_text.split("\n  VERB\n", 1)[1].split("\n\n", 1)[0]
    return tuple(re.findall(r"^    ([a-z_-]+)", block, flags=re.M))


def test_the_entry_point_is_main():
    project = tomllib.loads((POSTPROC / "pyproject.toml").read_text())
    assert project["project"]["scripts"] == {"wetcd-post": "wetcd_post.__main__:main"}


def test_every_verb_has_help(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    top = capsys.readouterr().out
    assert listed_verbs(top) == VERBS
    parser = _parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert tuple(sub.choices) == VERBS
    for action in sub._choices_actions:
        assert action.help, action.dest  # the line of the verb list
    for verb in VERBS:
        with pytest.raises(SystemExit) as e:
            main([verb, "--help"])
        assert e.value.code == 0, verb
        text = capsys.readouterr().out
        assert text.startswith(f"usage: python -m wetcd_post {verb} "), text
        described = text.split("\n\n")[1]  # the verb's description, after the usage
        assert described.strip().endswith("."), (verb, described)
        # every option and argument says what it is
        for a in sub.choices[verb]._actions:
            assert a.help, (verb, a.dest)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """`pip install ./postproc` into a fresh target folder (no dependencies: they are the venv's)."""
    target = tmp_path_factory.mktemp("pip_target")

    def pip_install(*flags):
        return subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                               "--no-deps", *flags, "--target", str(target), str(POSTPROC)],
                              capture_output=True, text=True, timeout=300)

    # Without build isolation where the venv can build wheels (setuptools and wheel present);
    # else pip fetches setuptools and wheel into an isolated build environment.
    r = pip_install("--no-build-isolation")
    if r.returncode != 0:
        if "No module named pip" in r.stderr:
            pytest.skip("pip is not installed in this Python")
        r = pip_install()
        if r.returncode != 0 and ("Could not find a version" in r.stderr or "NewConnectionError" in r.stderr):
            pytest.skip("pip install ./postproc needs setuptools and wheel: the venv has no wheel and "
                        f"the package index cannot be reached\n{r.stderr[-1000:]}")
    assert r.returncode == 0, r.stderr
    exe = target / "bin" / "wetcd-post"
    assert exe.is_file(), list(target.iterdir())
    env = dict(os.environ, PYTHONPATH=str(target))
    return exe, env


def test_pip_install_gives_wetcd_post(installed):
    exe, env = installed

    def run(*args):
        r = subprocess.run([sys.executable, str(exe), *args], capture_output=True, text=True, env=env,
                           timeout=120)
        assert r.returncode == 0, (args, r.stderr)
        return r.stdout

    top = run("--help")
    assert top.startswith("usage: wetcd-post "), top
    assert listed_verbs(top) == VERBS
    # (every verb's --help is checked through main above; each run here imports matplotlib)
    for verb in ("series", "triaxial"):
        assert run(verb, "--help").startswith(f"usage: wetcd-post {verb} ")
    # the installed package is this tree's, not the venv's own (editable) install
    r = subprocess.run([sys.executable, "-c", "import wetcd_post; print(wetcd_post.__file__)"],
                       capture_output=True, text=True, env=env, check=True)
    assert r.stdout.startswith(str(exe.parents[1])), r.stdout


def test_no_verb_is_an_error(capsys):
    with pytest.raises(SystemExit) as e:
        main([])
    assert e.value.code == 2
    assert "VERB" in capsys.readouterr().err


def test_plots_carry_units_and_the_scene_name(tmp_path, monkeypatch):
    """The series and snapshot figures: every axis label has a unit in brackets, and the
    title names the scene (scene.resolved.yaml, or the snapshot's scene_name attribute)."""
    import matplotlib.figure
    from test_postproc import series_table, write_series, write_snapshot

    from wetcd_post.plots import column_label, plot_series, plot_snapshot

    d = tmp_path / "run"
    d.mkdir()
    write_series(d, series_table())
    write_snapshot(d / "snap_00001200.h5")
    (d / "scene.resolved.yaml").write_text("name: synthetic\ntime: {dt: 0.01}\n")
    figures = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, *a, **k: figures.append(fig))
    plot_series(d)
    plot_series(d, tmp_path / "x.png", columns=["kinetic_energy", "wall.floor.force"])
    plot_snapshot(d / "snap_00001200.h5")
    assert len(figures) == 3
    for fig in figures:
        title = fig._suptitle.get_text() if fig._suptitle else fig.axes[0].get_title()
        assert "synthetic" in title, title
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                if label:
                    assert re.search(r"\[[^\]]+\]$", label), label
        visible = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
        assert all(ax.get_ylabel() for ax in visible)
    assert column_label("wall.lid.position") == "wall.lid.position [length]"
    assert column_label("no_such_column") == "no_such_column"
