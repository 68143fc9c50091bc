"""A compiled-kernel cache that cannot be read never breaks a run nor changes a verdict.

Each run is a fresh process with its own ``NUMBA_CACHE_DIR``. The kernels of a block-in-palm
analysis are compiled and cached once (:mod:`jampin.compiled`); each test copies that cache and
damages one kernel's file as a crash, a full disk or a bad sector would leave it (garbage in the
index, bit flips in the object code, truncation). The next run gives the same verdict, proof
value and method bit for bit, says so in one warning, and leaves a cache that the run after it
reads without a word.
"""

from __future__ import annotations

import os
import shutil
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


@pytest.fixture(scope="module")
def compiled(tmp_path_factory) -> tuple[Path, str]:
    """A cache holding the analysis's kernels, and what the analysis printed."""
    cache = tmp_path_factory.mktemp("kernels") / "cache"
    first = run(cache, "-c", ANALYSIS)
    assert first.returncode == 0 and "CacheWarning" not in first.stderr, first.stderr[-3000:]
    return cache, first.stdout


KERNEL = "pipeline_kernel.analyze_points-"  # the analysis's kernel, which Python calls (and loads)


def kernel_file(cache: Path, suffix: str) -> Path:
    """The cache file of :data:`KERNEL` ending in ``suffix`` (its index, or its object code)."""
    found = sorted(cache.rglob(f"{KERNEL}*{suffix}"))
    assert len(found) == 1, f"{KERNEL}*{suffix} under {cache}: {found}"
    return found[0]


def garbage_index(path: Path) -> None:
    path.write_bytes(b"\x80\x04not a pickle at all" * 3)


def flipped_object_code(path: Path) -> None:
    content = bytearray(path.read_bytes())
    for k in range(len(content) // 3, len(content), max(len(content) // 7, 1)):
        content[k] ^= 0xFF
    path.write_bytes(bytes(content))


def truncated(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])


@pytest.mark.parametrize("damage, suffix", [
    (garbage_index, ".jampin.nbi"),
    (flipped_object_code, ".jampin.1.nbc"),
    (truncated, ".jampin.1.nbc"),
])
def test_a_damaged_cache_is_compiled_again_with_one_warning(compiled, tmp_path, damage, suffix):
    source, printed = compiled
    cache = shutil.copytree(source, tmp_path / "cache")
    damage(kernel_file(cache, suffix))
    damaged = run(cache, "-c", ANALYSIS)
    assert damaged.returncode == 0, damaged.stderr[-3000:]
    assert damaged.stdout == printed  # the same verdict, proof value and method, bit for bit
    assert damaged.stderr.count("CacheWarning") == 1 and "could not be read" in damaged.stderr
    again = run(cache, "-c", ANALYSIS)  # the cache written by the damaged run is whole again
    assert (again.returncode, again.stdout, again.stderr) == (0, printed, "")


def test_the_command_says_it_in_one_line(compiled, tmp_path):
    source, _ = compiled
    cache = shutil.copytree(source, tmp_path / "cache")
    garbage_index(kernel_file(cache, ".jampin.nbi"))
    damaged = run(cache, "-m", "jampin", "analyze", "block_in_palm", "--set", "x=0.3")
    assert damaged.returncode == 0 and "impossible" in damaged.stdout, damaged.stderr[-3000:]
    lines = damaged.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("jampin: warning: the compiled-kernel cache in "), lines
