"""What a new machine gets: the environment is exactly the lock, the wheel alone is the product, and a
missing extra is one line naming it."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
import tomllib
import zipfile
from pathlib import Path

import httpx
import pytest
from packaging.requirements import Requirement

from conftest import until

ROOT = Path(__file__).resolve().parents[1]
LOCKS = ROOT / "requirements"
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)", re.MULTILINE)


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def pinned(text: str) -> dict[str, str]:
    return {canonical(name): version for name, version in _PIN.findall(text)}


def lock(name: str) -> dict[str, str]:
    return pinned((LOCKS / f"{name}.txt").read_text())


def project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_environment_holds_exactly_the_test_lock():
    freeze = subprocess.run([sys.executable, "-m", "pip", "freeze", "--all", "--exclude-editable"],
                            check=True, capture_output=True, text=True).stdout
    installed, locked = pinned(freeze), lock("test")
    assert {n: v for n, v in installed.items() if locked.get(n) != v} == {}, "installed, not as locked"
    assert {n: v for n, v in locked.items() if installed.get(n) != v} == {}, "locked, not installed"


def test_pip_check_finds_nothing_broken():
    check = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.parametrize(("name", "extras"), [("runtime", []), ("test", ["test"])])
def test_each_lock_meets_the_ranges_of_pyproject_and_hashes_every_pin(name, extras):
    meta = project()
    wanted = [Requirement(r) for r in meta["project"]["dependencies"]]
    wanted += [Requirement(r) for extra in extras for r in meta["project"]["optional-dependencies"][extra]]
    wanted += [Requirement(r) for r in meta["build-system"]["requires"]]  # the editable install's backend
    locked = lock(name)
    for requirement in wanted:
        version = locked.get(canonical(requirement.name))
        assert version is not None, f"{requirement.name} is not in requirements/{name}.txt"
        assert requirement.specifier.contains(version, prereleases=True), f"{requirement} but {version} is locked"
    entries = re.split(r"\n(?=[A-Za-z0-9])", (LOCKS / f"{name}.txt").read_text().split("\n", 2)[2])
    unhashed = [entry.split()[0] for entry in entries if "==" in entry and "--hash=sha256:" not in entry]
    assert unhashed == []


def test_the_runtime_lock_pins_what_the_test_lock_pins():
    runtime, test = lock("runtime"), lock("test")
    assert {n: (v, test.get(n)) for n, v in runtime.items() if test.get(n) != v} == {}
    assert set(test) - set(runtime) >= {canonical(Requirement(r).name)
                                        for r in project()["project"]["optional-dependencies"]["test"]} - set(runtime)


def _hidden(modules: list[str], argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``bimnav ARGV`` in a process of its own in which ``modules`` cannot be imported, as if not installed."""
    program = ("import sys\n"
               f"for name in {modules!r}:\n"
               "    sys.modules[name] = None  # import raises ImportError, as for a package not installed\n"
               "from bimnav.cli import main\n"
               f"sys.exit(main({argv!r}))\n")
    return subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize(("module", "extra", "argv"), [
    ("cyclonedds", "ros2", ["serve", "demo.ifc", "--robot", "ros2"]),
    ("cyclonedds", "ros2", ["serve", "demo.ifc", "--robot", "nav2"]),
    ("cyclonedds", "ros2", ["twin", "demo.ifc", "--ros2"]),
    ("foxglove", "foxglove", ["serve", "demo.ifc", "--foxglove", "{port}"]),
    ("foxglove", "foxglove", ["twin", "demo.ifc", "--ros2", "--foxglove", "{port}"]),
    ("bcf", "bcf", ["bcf", "demo.ifc", "--state", "site.db", "-o", "findings.bcf"]),
])
def test_a_command_that_needs_a_missing_extra_says_which_in_one_line(demo_ifc, tmp_path, module, extra, argv):
    from bimnav.navigation.site_store import SiteStore

    (tmp_path / "demo.ifc").symlink_to(demo_ifc)
    SiteStore(tmp_path / "site.db").close()
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    run = _hidden([module], [a.format(port=port) for a in argv], tmp_path)
    assert run.returncode == 2, run.stderr
    assert run.stderr.splitlines() == [run.stderr.strip()], run.stderr  # one line
    assert f"pip install 'bimnav[{extra}]'" in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "findings.bcf").exists()


def test_the_optional_packages_are_the_extras_the_messages_name():
    extras = project()["project"]["optional-dependencies"]
    assert [canonical(Requirement(r).name) for r in extras["ros2"]] == ["cyclonedds"]
    assert [canonical(Requirement(r).name) for r in extras["foxglove"]] == ["foxglove-sdk"]
    assert [canonical(Requirement(r).name) for r in extras["bcf"]] == ["bcf-client"]


def _run(command: list[str | Path], **options) -> subprocess.CompletedProcess[str]:
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True, timeout=900, **options)
    assert done.returncode == 0, f"{command}: {done.stdout}\n{done.stderr}"
    return done


def _first_answer(url: str, server: subprocess.Popen[str]) -> httpx.Response:
    """The first answer of a server that is starting: connections refused until it listens."""
    deadline = time.monotonic() + 300  # a hang guard, not a rate
    while True:
        try:
            return httpx.get(url, timeout=60)
        except httpx.ConnectError:
            if server.poll() is not None or time.monotonic() > deadline:
                raise
            time.sleep(0.1)


@pytest.mark.slow
def test_the_wheel_installed_alone_in_a_fresh_environment_serves_the_demo(tmp_path):
    from bimnav._version import __version__

    dist = tmp_path / "dist"
    # the sdist, then the wheel built from it (so the sdist holds what the wheel needs), with the locked backend
    _run([sys.executable, "-m", "build", "--no-isolation", "--outdir", dist, ROOT])
    wheel = next(dist.glob("bimnav-*.whl"))
    assert next(dist.glob("bimnav-*.tar.gz"))
    static = ROOT / "src/bimnav/app/server/static"
    shipped = {f"bimnav/app/server/static/{p.relative_to(static)}" for p in static.rglob("*") if p.is_file()}
    assert shipped <= set(zipfile.ZipFile(wheel).namelist())

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", venv])
    python, bimnav = venv / "bin/python", venv / "bin/bimnav"
    _run([python, "-m", "pip", "install", "-q", "--require-hashes", "-r", LOCKS / "runtime.txt"])
    _run([python, "-m", "pip", "install", "-q", "--no-deps", wheel])
    _run([python, "-m", "pip", "check"])
    work = tmp_path / "work"  # outside the checkout, with nothing of it on the path
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env |= {"BIMNAV_CACHE_DIR": str(tmp_path / "cache"), "BIMNAV_TOKEN": "packaging-test-token-0123"}
    where = _run([python, "-c", "import bimnav; print(bimnav.__file__)"], cwd=work, env=env).stdout.strip()
    assert Path(where).is_relative_to(venv), where

    assert _run([bimnav, "--version"], cwd=work, env=env).stdout.strip() == f"bimnav {__version__}"
    _run([bimnav, "demo-building", "demo.ifc"], cwd=work, env=env)
    inspected = _run([bimnav, "inspect", "demo.ifc", "--json"], cwd=work, env=env).stdout
    assert '"CORRIDOR OUEST"' in inspected

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = subprocess.Popen([bimnav, "demo", "--port", str(port)], cwd=work, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        assert server.stdout is not None
        for line in server.stdout:  # it prints the address as it starts to listen
            if f":{port}/?token=" in line:
                break
        else:
            pytest.fail(f"bimnav demo ended: {server.stderr.read() if server.stderr else ''}")
        base = f"http://127.0.0.1:{port}"
        page = _first_answer(f"{base}/", server)
        assert page.status_code == 200 and 'src="/static/js/main.js"' in page.text
        # the page comes at once; the API once the building is read and the robot started
        assert until(lambda: httpx.get(f"{base}/api/health", timeout=60).json()["ready"], 300)
        assert httpx.get(f"{base}/api/state", timeout=60).status_code == 200
        for name in sorted(shipped):
            path = name.removeprefix("bimnav/app/server")
            reply = httpx.get(f"{base}{path}", timeout=60)
            assert reply.status_code == 200 and reply.content == (static / path.removeprefix("/static/")).read_bytes()
    finally:
        server.terminate()
        server.wait(timeout=60)


def test_a_missing_extra_error_pickles_as_made():  # it may cross from the render process to the server
    import pickle

    from bimnav.errors import MissingExtraError

    error = MissingExtraError("writing BCF", "IfcOpenShell's bcf-client", "bcf")
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) == "writing BCF needs IfcOpenShell's bcf-client: pip install 'bimnav[bcf]'"
    assert again.extra == "bcf"
