"""How the C++ core was compiled: the vector instruction set chosen by the CMake option KIDO_SIMD."""

import os
import pathlib

import kido
import pytest


def _cpu_flags():
    cpuinfo = pathlib.Path("/proc/cpuinfo")
    if not cpuinfo.exists():
        return set()
    for line in cpuinfo.read_text().splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def test_simd_instruction_set_is_one_of_the_documented_values():
    assert kido.simd_instruction_set() in {"avx2-fma", "default"}


def test_auto_detection_uses_avx2_where_the_cpu_has_it():
    # scripts/setup.sh builds with the default KIDO_SIMD=auto on this machine: a CPU with AVX2 and FMA must
    # get the AVX2 build, one without must get the compiler's default (else the module would not even load).
    if "KIDO_SIMD" in os.environ.get("CMAKE_ARGS", ""):
        pytest.skip("KIDO_SIMD was set explicitly for this build")
    flags = _cpu_flags()
    expected = "avx2-fma" if {"avx2", "fma"} <= flags else "default"
    assert kido.simd_instruction_set() == expected
