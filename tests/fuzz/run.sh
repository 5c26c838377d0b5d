#!/usr/bin/env bash
# The fuzz tests' driver (CTest label "fuzz"; tests/CMakeLists.txt registers it).
#   run.sh build SRC BIN CC        configure and build the harnesses with clang in BIN/fuzz
#   run.sh fuzz  SRC BIN NAME SECS replay tests/fuzz/regressions/NAME, then fuzz NAME for SECS
# NAME is a harness without its fuzz_ prefix: scene_text, scene_set, exr_read. The seed corpus
# in the tree is only read; what the fuzzer adds goes to BIN/fuzz/corpus/NAME, and a finding
# to BIN/fuzz/artifacts/NAME/.
set -euo pipefail

mode=$1 src=$2 bin=$3
fz=$bin/fuzz

if [ "$mode" = build ]; then
  cc=$4
  cmake -S "$src/tests/fuzz" -B "$fz" -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE=
  cmake --build "$fz" -j "${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
  exit 0
fi

name=$4 secs=$5
exe=$fz/fuzz_$name
if [ ! -x "$exe" ]; then
  echo "fuzz: $exe is not built (the fuzz_build test builds it)" >&2
  exit 1
fi
case $name in
  scene_text) dict=scene.dict max_len=8192 ;;
  scene_set)  dict=scene.dict max_len=1024 ;;
  exr_read)   dict=exr.dict   max_len=16384 ;;
  *) echo "fuzz: unknown harness $name" >&2; exit 1 ;;
esac

# -timeout: one input taking 10 s is a finding (the loaders take microseconds);
# -rss_limit_mb: also the largest single allocation (-malloc_limit_mb defaults to it);
# the harnesses set UMBRA_MEMORY_LIMIT=256M, so a loader that checks refuses well below it.
opts=(-timeout=10 -rss_limit_mb=2048 -max_len=$max_len -dict="$src/tests/fuzz/$dict"
      -print_final_stats=1)
export TMPDIR=$fz/tmp
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
mkdir -p "$TMPDIR" "$fz/corpus/$name" "$fz/artifacts/$name"

# Reproducers of problems found before: each must now run clean.
shopt -s nullglob
regs=("$src/tests/fuzz/regressions/$name"/*)
shopt -u nullglob
if ((${#regs[@]})); then
  echo "fuzz: replaying ${#regs[@]} reproducer(s) from tests/fuzz/regressions/$name"
  if ! "$exe" "${opts[@]}" "${regs[@]}"; then
    echo "fuzz: a reproducer in tests/fuzz/regressions/$name fails again (see above)" >&2
    exit 1
  fi
fi

rm -f "$fz/artifacts/$name"/*
echo "fuzz: $name for $secs s"
if "$exe" "${opts[@]}" -max_total_time="$secs" -artifact_prefix="$fz/artifacts/$name/" \
     "$fz/corpus/$name" "$src/tests/fuzz/corpus/$name"; then
  exit 0
fi
echo "fuzz: $name found a problem; the input is in $fz/artifacts/$name/:" >&2
ls -l "$fz/artifacts/$name" >&2 || true
echo "fuzz: replay it with $exe FILE; shrink it with $exe -minimize_crash=1 -runs=100000 FILE;" \
     "once fixed, add it to tests/fuzz/regressions/$name/" >&2
exit 1
