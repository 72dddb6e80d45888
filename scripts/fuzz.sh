#!/usr/bin/env bash
# libFuzzer targets of the input readers (tests/fuzz/, docs/ECOSYSTEM.md "Fuzzing").
#   bash scripts/fuzz.sh                 # build build-fuzz/, run each target FUZZ_SHORT_RUNS (3000) times from seed FUZZ_SEED (1)
#   bash scripts/fuzz.sh --long          # each target to 1e6 executions (FUZZ_RUNS; FUZZ_MAX_SECONDS caps it)
#   bash scripts/fuzz.sh --long fuzz_set # only the named targets
#   JOBS=1 bash scripts/fuzz.sh          # build parallelism (default 2)
# One fuzz process at a time (libFuzzer in-process: no -jobs, no -fork). New corpus entries go to build-fuzz/corpus/,
# crashes, hangs and leaks to build-fuzz/artifacts/TARGET/; any finding fails the script.
# A finding, once fixed, goes to tests/fuzz/regressions/TARGET/ with a NAME.expect file (the
# GoogleTest FuzzRegressions of the normal build feeds it to the reader).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
mode=short
targets=()
for a in "$@"; do
  case "$a" in
    --long) mode=long ;;
    fuzz_*) targets+=("$a") ;;
    *) echo "usage: $0 [--long] [fuzz_scene|fuzz_set|fuzz_particles|fuzz_checkpoint ...]" >&2; exit 1 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene fuzz_set fuzz_particles fuzz_checkpoint)

bash scripts/install_deps.sh
build=build-fuzz
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DWETCD_FUZZ=ON -DCMAKE_BUILD_TYPE=Fuzz \
        -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
fi
cmake --build "$build" -j "${JOBS:-2}"

# Leaks of Open MPI and HDF5 (kept until exit) are suppressed as in scripts/sanitize.sh; Open MPI
# keeps its components loaded so that the suppressions can name them.
cat scripts/lsan.supp tests/fuzz/lsan.supp >"$build/lsan.supp"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/$build/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export OMPI_MCA_mca_base_component_disable_dlclose=1 OMPI_MCA_btl=self OMPI_MCA_pml=ob1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# --long: FUZZ_MAX_SECONDS (default 0: none) caps each target's time when 1e6 runs take too long.
# The short run (CTest fuzz_short) is a fixed number of executions from a fixed seed, so that it
# explores the same inputs every time: it passes or fails the same way on every machine, never by
# chance (HDF5 1.10's over-read in tests/fuzz/hdf5_known/ is reachable by a long random run).
# FUZZ_SECONDS only caps it on a slow machine.
if [ "$mode" = long ]; then
  budget=(-runs="${FUZZ_RUNS:-1000000}" -max_total_time="${FUZZ_MAX_SECONDS:-0}")
else
  budget=(-seed="${FUZZ_SEED:-1}" -runs="${FUZZ_SHORT_RUNS:-3000}" -max_total_time="${FUZZ_SECONDS:-120}")
fi
failed=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  corpus="$build/corpus/$name" artifacts="$build/artifacts/$name/" log="$build/logs/$t.$mode.log"
  # The short run starts from the checked-in seeds alone (what earlier runs added would change
  # what it explores); its new entries are dropped.
  [ "$mode" = short ] && corpus="$build/corpus/short/$name" && rm -rf "$corpus"
  mkdir -p "$corpus" "$artifacts" "$build/logs"
  # -timeout: an input that takes 10 s is a hang; -max_len: the seed checkpoints are a few kB
  # (16 kB: a mutated file must be able to grow past them).
  set +e
  # The short run fuzzes checkpoints through the plan writer alone (fuzz_checkpoint.cpp says why).
  [ "$mode" = short ] && export WETCD_FUZZ_PLANS_ONLY=1
  "$build/$t" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=32768 \
      -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" "tests/fuzz/corpus/$name" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || true)
  echo "$t: rc $rc, ${runs:-?} executions${secs:+ in $secs s}, corpus $(ls "$corpus" | wc -l) new entries, log $log"
  if [ $rc -ne 0 ]; then
    failed=1
    grep -m5 -E 'ERROR|SUMMARY|Test unit written' "$log" || true
  fi
done
exit $failed
