"""The README's concrete commands, run verbatim (issue 17: its first --set example was refused by the
default scene). Every `sievedem ...` snippet of the README without a placeholder (an upper-case word
such as SCENE or DIR, [options], "...", alternatives a|b) is run as written with SIEVEDEM_BINARY for
`sievedem`, and every --set example of the paragraph that introduces --set is applied to the default
scene through `info`; each must exit 0. The counts are checked too, so that a README rewritten past
the patterns below fails here instead of passing with nothing run."""
import os
import re
import shlex
import subprocess

import pytest

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.environ.get("SIEVEDEM_BINARY")
README = open(os.path.join(SOURCE, "README.md"), encoding="utf-8").read()

pytestmark = pytest.mark.skipif(not BINARY, reason="SIEVEDEM_BINARY is unset (CTest's python.load sets it)")

PLACEHOLDER = re.compile(r"[A-Z]{2,}|\[|\.\.\.|\||<")


def concrete_commands():
    cmds = sorted({m for m in re.findall(r"`(sievedem [^`]+)`", README) if not PLACEHOLDER.search(m)})
    return [c for c in cmds if c != "sievedem sweep"]  # a word in a sentence, not a command


def set_examples():
    para = README[README.index("`--set` takes a TOML value:"):]
    para = para[:para.index("\n\n")]
    return re.findall(r"`(--set [^`]+)`", para)


def run(argv, cwd):
    return subprocess.run(argv, capture_output=True, text=True, timeout=120, cwd=cwd)


def test_the_readme_has_the_commands_this_test_runs():
    assert len(concrete_commands()) >= 3, concrete_commands()
    assert len(set_examples()) >= 4, set_examples()


@pytest.mark.parametrize("command", concrete_commands())
def test_concrete_command_runs_verbatim(command, tmp_path):
    argv = shlex.split(command)
    argv[0] = BINARY
    done = run(argv, tmp_path)
    assert done.returncode == 0, f"{command}: exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    assert done.stdout.strip(), command


@pytest.mark.parametrize("example", set_examples())
def test_set_example_is_accepted_by_the_default_scene(example, tmp_path):
    argv = [BINARY, "info", os.path.join(SOURCE, "scenes", "thesis-sieve.toml")] + shlex.split(example)
    done = run(argv, tmp_path)
    assert done.returncode == 0, f"{example}: exit {done.returncode}\n{done.stderr}"
