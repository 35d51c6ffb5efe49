"""Fuzzed command lines (hypothesis, issue 14 §3): every option of every subcommand given a
wrong value (NaN, inf, negative, zero, huge, not a number, empty, malformed ranges and
settings). Each case is refused with one line (argparse's usage error, or ``hydrofold CMD:
error: ...``) and exit status 2, writing nothing, or accepted; nothing else escapes. A run or
a sweep point that would start is stopped where the solver would begin (so the cases stay
fast): the scene and every setting are checked by then."""

from __future__ import annotations

import os

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

pytestmark = pytest.mark.dolfinx  # `run` imports the FE stack for a valid scene

#: Values that are wrong for most options, and some that are right for many.
BAD = ["nan", "inf", "-inf", "-1", "0", "-0", "1e308", "-1e308", "1e-320", "abc", "", " ",
       "1,2", "1:2", "1:2:3", "0:0:0", "-0.03:0:-5", "1/0", "0/0", "2/1", "=", "a=b",
       "loading.mu_end=nan", "loading.mu_end=1e300", "loading.mu_end=", "mesh.size=-1",
       "model.kind=shell", "x.y.z=1", "loading=1", "-", "ü", "9" * 400, "[1,2]", "{}"]
VALUES = st.one_of(st.sampled_from(BAD), st.text(min_size=0, max_size=12).filter(
    lambda s: "\x00" not in s), st.floats(allow_nan=True, allow_infinity=True).map(repr))

#: A valid, cheap command line per subcommand and the options it takes a value for.
COMMANDS = {
    "swell": (["swell"], ["--Nv", "--chi", "--mu", "--plot", "--out"]),
    "run": (["run", "square-plate", "--quiet"], ["--set", "--branch", "--out"]),
    "sweep": (["sweep", "square-plate", "--set", "loading.mu_end=-0.0105,-0.011", "--quiet"],
              ["--set", "--jobs", "--shard", "--at", "--track", "--out"]),
    "check": (["check"], ["scene"]),
    "curvature": (["bilayer", "curvature", "--h1", "0.025", "--h2", "0.1"],
                  ["--h1", "--h2", "--t", "--D", "--C0", "--Omega", "--E1", "--E2",
                   "--fraction"]),
    "design": (["bilayer", "design", "--curvature", "0.1", "--time", "30"],
               ["--curvature", "--time", "--total-thickness", "--D", "--E1", "--E2"]),
}
EXAMPLES = int(os.environ.get("HYDROFOLD_FUZZ_EXAMPLES", "150"))


class Reached(Exception):
    """The command line was valid as far as the solver."""


@pytest.fixture
def stopped_before_solving(monkeypatch):
    import hydrofold.run
    import hydrofold.sweep

    def stop(*args, **kwargs):
        raise Reached

    monkeypatch.setattr(hydrofold.run, "run_scene", stop)
    monkeypatch.setattr(hydrofold.sweep, "_run_point", lambda *args: "complete")


@pytest.mark.filterwarnings("error::RuntimeWarning")  # no overflow reaches a user's screen
@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_wrong_option_value_is_one_line_and_exit_2_or_accepted(tmp_path_factory, capsys,
                                                                 monkeypatch,
                                                                 stopped_before_solving,
                                                                 data):
    from hydrofold.cli import main

    command = data.draw(st.sampled_from(sorted(COMMANDS)), label="command")
    base, options = COMMANDS[command]
    option = data.draw(st.sampled_from(options), label="option")
    value = data.draw(VALUES, label="value")
    folder = tmp_path_factory.mktemp("cli")
    monkeypatch.chdir(folder)  # relative paths (--plot abc, results/...) land here
    out = folder / "out"
    argv = [*base, *(["--out", str(out)] if "--out" in options and option != "--out" else [])]
    argv += [value] if option == "scene" else [option, value]
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse: a usage line and one error line
        code = exit_.code
        assert code == 2, (argv, code)
        err = capsys.readouterr().err.strip().splitlines()
        assert err and "error:" in err[-1], (argv, err)
    except Reached:
        return
    else:
        captured = capsys.readouterr()
        err = captured.err.strip().splitlines()
        if code == 2:
            assert len(err) == 1 and err[0].startswith(
                f"hydrofold {argv[0]}: error:"), (argv, err)
        else:
            assert code == 0, (argv, code, err)
            if argv[0] == "bilayer":  # no result that is not a number
                words = captured.out.lower().replace("(", " ").replace(",", " ").split()
                assert not {"nan", "inf", "-inf"} & set(words), (argv, captured.out)
    if code == 2:
        assert not out.exists(), argv
        assert sorted(p.name for p in folder.iterdir()) == [], (argv, list(folder.iterdir()))
