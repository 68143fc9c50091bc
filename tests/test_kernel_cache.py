"""A compiled-kernel cache that cannot be read never breaks a run nor changes a verdict.

Each run is a fresh process with its own ``NUMBA_CACHE_DIR``: the first compiles the kernels of
a block-in-palm analysis and caches them (:mod:`jampin.compiled`); then the cache files are
damaged as a crash, a full disk or a bad sector would leave them (garbage in the index, bit
flips in the object code, truncation), and the next run gives the same verdict and proof value
bit for bit, says so in one warning, and leaves a cache the run after reads without a word.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ANALYSIS = (
    "import jampin.scenes\n"
    "result = jampin.scenes.block_in_palm().analyze(0.3)\n"
    "print(result.verdict.value, float(result.proof_value).hex(), result.method)\n"
)


def run(cache: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=600,
                          cwd=tempfile.gettempdir(), env=env)


def files(cache: Path, pattern: str) -> list[Path]:
    found = sorted(cache.rglob(pattern))
    assert found, f"no {pattern} under {cache}"
    return found


def garbage_index(path: Path) -> None:
    path.write_bytes(b"\x80\x04not a pickle at all" * 3)


def flipped_object_code(path: Path) -> None:
    content = bytearray(path.read_bytes())
    for k in range(len(content) // 3, len(content), max(len(content) // 7, 1)):
        content[k] ^= 0xFF
    path.write_bytes(bytes(content))


def truncated(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])


@pytest.mark.parametrize("damage, pattern", [
    (garbage_index, "*.jampin.nbi"),
    (flipped_object_code, "*.jampin.*.nbc"),
    (truncated, "*.jampin.*.nbc"),
])
def test_a_damaged_cache_is_compiled_again_with_one_warning(tmp_path, damage, pattern):
    cache = tmp_path / "cache"
    first = run(cache, "-c", ANALYSIS)
    assert first.returncode == 0 and "CacheWarning" not in first.stderr, first.stderr[-3000:]
    for path in files(cache, pattern):
        damage(path)
    damaged = run(cache, "-c", ANALYSIS)
    assert damaged.returncode == 0, damaged.stderr[-3000:]
    assert damaged.stdout == first.stdout  # the same verdict, proof value and method, bit for bit
    assert damaged.stderr.count("CacheWarning") == 1 and "could not be read" in damaged.stderr
    again = run(cache, "-c", ANALYSIS)  # the cache written by the damaged run is whole again
    assert (again.returncode, again.stdout, again.stderr) == (0, first.stdout, "")


def test_the_command_says_it_in_one_line(tmp_path):
    cache = tmp_path / "cache"
    command = ["-m", "jampin", "analyze", "block_in_palm", "--set", "x=0.3"]
    first = run(cache, *command)
    assert first.returncode == 0, first.stderr[-3000:]
    for path in files(cache, "*.jampin.nbi"):
        garbage_index(path)
    damaged = run(cache, *command)
    assert damaged.returncode == 0 and "impossible" in damaged.stdout
    lines = damaged.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("jampin: warning: the compiled-kernel cache in "), lines
