"""The output folder: one writer at a time, a foreign benchmark.db left alone, --resume repairing surplus runs."""

from __future__ import annotations

import hashlib
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from harness_helpers import LONG, bench, run_rows, start_bench, table, write

from kns_ompl.harness.lock import LOCK_FILE, FolderInUse, output_lock


def _wait_for_lock(out: Path, proc, timeout: float = 60.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        lock = out / LOCK_FILE
        text = lock.read_text() if lock.exists() else ""
        if text.endswith("\n"):
            return text
        time.sleep(0.02)
    raise AssertionError("the first benchmark never took the lock")


def _no_surplus(db: Path) -> dict:
    rows = run_rows(db)  # asserts no duplicate (experiment, planner, run)
    full = table(db, "SELECT experiments.id, experiments.runcount, count(*), count(DISTINCT runs.plannerid) "
                     "FROM runs JOIN experiments ON experiments.id = runs.experimentid GROUP BY experiments.id")
    for experiment, runcount, n, planners in full:
        assert n <= runcount * planners, f"experiment {experiment} holds {n} runs"
    return rows


@pytest.mark.slow
@pytest.mark.parametrize("second", [(), ("--resume",)], ids=["plain", "resume"])
def test_a_second_bench_on_the_same_out_is_refused_with_one_line(tmp_path, second):
    runs = 40
    config = write(tmp_path / "tiny.toml", LONG.format(runs=runs))
    out = tmp_path / "out"
    first = start_bench(config, out)
    holder = _wait_for_lock(out, first)
    assert holder.startswith(f"pid {first.pid} on ")
    other = start_bench(config, out, *second)
    _, err = other.communicate(timeout=120)
    first_out, first_err = first.communicate(timeout=120)
    assert first.returncode == 0, first_err
    if first_out.count("runs in") and other.returncode == 0:  # the first had finished: the second joined
        pytest.skip("the first benchmark finished before the second started")
    assert other.returncode == 2 and err.count("\n") == 1, err
    assert f"is in use by another kns-ompl bench (pid {first.pid} on " in err and "Traceback" not in err
    rows = _no_surplus(out / "benchmark.db")
    assert len(rows) == 2 * 2 * runs  # grid-apf and rrtconnect, each raw and +kns
    assert table(out / "benchmark.db", "SELECT count(*) FROM experiments") == [(1,)]
    assert not (out / LOCK_FILE).exists()


def test_a_lock_file_left_by_a_killed_process_does_not_block(tmp_path):
    config = write(tmp_path / "tiny.toml", LONG.format(runs=1))
    out = tmp_path / "out"
    write(out / LOCK_FILE, "pid 999999 on elsewhere since 2026-01-01T00:00:00: kns-ompl bench\n")
    code, stdout, err = bench("bench", config, "--out", out)
    assert code == 0, err
    assert len(run_rows(out / "benchmark.db")) == 2 * 2 and not (out / LOCK_FILE).exists()  # each raw and +kns


def test_the_lock_is_reentrant_here_and_exclusive_for_other_processes(tmp_path):
    probe = ("import sys; from kns_ompl.harness.lock import output_lock\n"
             "try:\n    with output_lock(sys.argv[1]): pass\nexcept Exception as e: print(type(e).__name__, e)")
    with output_lock(tmp_path) as path, output_lock(tmp_path):
        assert path.read_text().startswith("pid ")
        result = subprocess.run([sys.executable, "-c", probe, str(tmp_path)], capture_output=True, text=True)
        assert result.stdout.startswith("FolderInUse") and str(tmp_path) in result.stdout
        assert issubclass(FolderInUse, Exception)
    assert not path.exists()


def _foreign_sqlite(path: Path) -> None:
    with sqlite3.connect(path) as conn:
        conn.execute("CREATE TABLE photos (id INTEGER, caption TEXT)")


def _damaged_sqlite(path: Path) -> None:
    with sqlite3.connect(path) as conn:
        conn.execute("CREATE TABLE runs (id INTEGER)")
        conn.executemany("INSERT INTO runs VALUES (?)", [(i,) for i in range(2000)])
    data = bytearray(path.read_bytes())
    data[4096:8192] = b"\xff" * 4096  # a page of garbage
    path.write_bytes(bytes(data))


BAD_DATABASES = {
    "a folder": (lambda p: p.mkdir(), "is a folder, not a benchmark database"),
    "not SQLite": (lambda p: p.write_bytes(b"PK\x03\x04 a zip file, not a database" * 100), "not a readable SQLite"),
    "another program's": (_foreign_sqlite, "an SQLite file without OMPL's experiments, plannerConfigs, runs"),
    "damaged": (_damaged_sqlite, "not a benchmark database"),
}


@pytest.mark.parametrize("case", sorted(BAD_DATABASES))
def test_an_existing_benchmark_db_that_is_not_ours_is_refused_and_left_untouched(tmp_path, case):
    make, message = BAD_DATABASES[case]
    config = write(tmp_path / "tiny.toml", LONG.format(runs=1))
    out = tmp_path / "out"
    out.mkdir()
    db = out / "benchmark.db"
    make(db)
    before = sorted(p.name for p in out.iterdir())
    digest = hashlib.sha256(db.read_bytes()).hexdigest() if db.is_file() else None
    code, stdout, err = bench("bench", config, "--out", out)
    assert code == 2 and stdout == "" and err.count("\n") == 1, err
    assert str(db) in err and message in err
    assert sorted(p.name for p in out.iterdir()) == before  # no lock, console or journal left behind
    assert (hashlib.sha256(db.read_bytes()).hexdigest() if db.is_file() else None) == digest


def test_resume_removes_duplicate_and_surplus_runs(tmp_path):
    config = write(tmp_path / "tiny.toml", LONG.format(runs=2))
    out = tmp_path / "out"
    assert bench("bench", config, "--out", out)[0] == 0
    db = out / "benchmark.db"
    clean = run_rows(db, timings=False)
    with sqlite3.connect(db) as conn:  # what two writers without a lock left: 8 duplicates, 1 run too many
        columns = [r[1] for r in conn.execute("PRAGMA table_info(runs)") if r[1] != "id"]
        names = ", ".join(columns)
        conn.execute(f"INSERT INTO runs ({names}) SELECT {names} FROM runs ORDER BY id")
        conn.execute(f"INSERT INTO runs ({names}) SELECT {names.replace('run_index', '7')} FROM runs LIMIT 1")
    assert table(db, "SELECT count(*) FROM runs") == [(17,)]  # 2 planners x 2 runs, each raw and +kns, twice; +1
    code, stdout, err = bench("bench", config, "--out", out, "--resume")
    assert code == 0, err
    assert "resumed, removed 9 surplus runs (duplicates or beyond the config), 4/4 runs" in stdout
    assert run_rows(db, timings=False) == clean
    log = (out / "SE01-1.log").read_text()
    assert log.count("\n2 runs\n") == 4  # the log, written again, lists each planner entry's 2 runs (P and P+kns)
    code, stdout, _ = bench("bench", config, "--out", out, "--resume")
    assert code == 0 and "removed" not in stdout and stdout.splitlines()[-1].startswith("0 runs")
