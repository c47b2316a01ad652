"""Cold start with byte-code vs without: ``evakit --help`` and ``evakit analyze``, same run.

Two throw-away venvs are made from uv's cache, exactly as locked, with evakit itself installed
into each (``--no-editable``): one with ``--compile-bytecode`` (what ``scripts/setup.sh`` does),
one without (uv's default, the baseline). Every command is a fresh process with
``PYTHONDONTWRITEBYTECODE=1``, as CI sets it, so the source-only venv compiles every import
from source on every run and never caches the result. Runs alternate between the two venvs.
The operating system's file cache is warm for both (it is not dropped), so the difference is
the compile step alone.

Usage: ``python benchmarks/bench_bytecode.py [--quick]``
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def find_uv() -> str:
    """uv's binary, looked for where scripts/setup.sh looks (PATH, ~/.local/bin, the uv module)."""
    found = shutil.which("uv")
    if found:
        return found
    local = Path.home() / ".local" / "bin" / "uv"
    if local.is_file():
        return str(local)
    for python in ("python3", sys.executable):
        result = subprocess.run([python, "-c", "import uv; print(uv.find_uv_bin())"],
                                capture_output=True, text=True)
        if result.returncode == 0 and result.stdout.strip():
            return result.stdout.strip()
    raise RuntimeError("uv not found (scripts/setup.sh installs it)")


def make_venv(uv: str, venv: Path, *, compiled: bool) -> Path:
    """A venv of the locked runtime dependencies and evakit; returns its ``bin`` folder."""
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "UV_COMPILE_BYTECODE")}
    env["UV_PROJECT_ENVIRONMENT"] = str(venv)
    cmd = [uv, "sync", "--frozen", "--offline", "--no-dev", "--no-editable", "--quiet",
           "--project", str(REPO), "--python", sys.executable]
    if compiled:
        cmd.append("--compile-bytecode")
    subprocess.run(cmd, check=True, env=env, cwd=venv.parent)
    return venv / "bin"


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPYCACHEPREFIX", "PYTHONPATH")}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _time(cmd: list[str], cwd: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=cwd, env=_env(), stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _spread(times: list[float]) -> str:
    return (f"median {statistics.median(times):.3f} s, min {min(times):.3f}, "
            f"max {max(times):.3f} (n={len(times)})")


def run(quick: bool = False) -> list[dict]:
    """Median wall times of both commands from the compiled and the source-only venv."""
    repeats = 3 if quick else 7
    uv = find_uv()
    rows = []
    with tempfile.TemporaryDirectory(prefix="evakit-bench-bytecode-") as tmp:
        root = Path(tmp)
        t0 = time.perf_counter()
        bins = {"source only": make_venv(uv, root / "source", compiled=False)}
        t1 = time.perf_counter()
        bins["compiled"] = make_venv(uv, root / "compiled", compiled=True)
        t2 = time.perf_counter()
        print(f"# bench_bytecode: venv without byte-code in {t1 - t0:.1f} s, with it in "
              f"{t2 - t1:.1f} s")
        exp = root / "exp"
        subprocess.run([str(bins["source only"] / "evakit"), "simulate", "responses", "eva2019",
                        "-e", str(exp)], check=True, cwd=root, env=_env(),
                       stdout=subprocess.DEVNULL)
        responses = exp / "responses.csv"
        commands = {
            "evakit --help": lambda b, k: [str(b / "evakit"), "--help"],
            "evakit analyze": lambda b, k: [str(b / "evakit"), "analyze", str(responses),
                                            "-o", str(root / f"report-{b.parent.name}-{k}")],
        }
        for name, make in commands.items():
            times: dict[str, list[float]] = {"source only": [], "compiled": []}
            for k in range(repeats):
                order = ("source only", "compiled") if k % 2 == 0 else ("compiled", "source only")
                for variant in order:
                    times[variant].append(_time(make(bins[variant], k), root))
            for variant, values in times.items():
                print(f"# bench_bytecode: {name}, {variant}: {_spread(values)}")
            subject = statistics.median(times["compiled"])
            baseline = statistics.median(times["source only"])
            rows.append({
                "benchmark": "cold start (PYTHONDONTWRITEBYTECODE=1)",
                "subject": f"{name}, compiled venv",
                "baseline": f"{name}, source-only venv",
                "subject_median_s": subject,
                "baseline_median_s": baseline,
                "ratio": subject / baseline,
            })
    return rows


def main() -> None:
    from run_all import run_script

    run_script(run, __doc__)


if __name__ == "__main__":
    main()
