#!/bin/sh
# The per-ISA objects (*Avx2.cpp.o, *Avx512.cpp.o) of the core define only their entry points:
# no weak definition (an inline function or template instance) that the linker could pick for
# the whole program, which would put AVX instructions into code every CPU runs
# (engines/bond/BondKernelSimd.hpp). Arguments: the core's object files. Run by ctest.
n=0
for o in "$@"; do
  case "$o" in
    *Avx2.cpp.o|*Avx512.cpp.o)
      n=$((n + 1))
      if nm -C "$o" | grep -E ' [VWu] '; then
        echo "weak definitions in $o"
        exit 1
      fi
      ;;
  esac
done
echo "$n per-ISA objects checked"
test "$n" -ge 4
