#!/usr/bin/env bash
# Reliability checks that need more than stable `cargo test` (issue 13):
#   1. each libFuzzer target for FUZZ_SECONDS (default 60) from the seed corpus;
#   2. the C API tests under AddressSanitizer + LeakSanitizer (nightly);
#   3. a subset of the fmpy tests under valgrind memcheck.
# Each must report 0 errors and 0 bytes definitely lost. Run from anywhere:
#   bash tests/reliability.sh            # all three
#   bash tests/reliability.sh fuzz asan  # a selection
# Needs the nightly toolchain, valgrind and python3 with venv; installs
# cargo-fuzz and .venv when missing. Long soaks: tests/soak.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
FUZZ_SECONDS="${FUZZ_SECONDS:-60}"
HOST="$(rustc -vV | sed -n 's/^host: //p')"
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(fuzz asan valgrind)

need_nightly() {
  rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
}

run_fuzz() {
  need_nightly
  command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
  for target in fmi2_calls fmi2_state_bytes; do
    work="$(mktemp -d)"
    echo "== fuzz $target for ${FUZZ_SECONDS}s"
    # New inputs go to the scratch directory; the committed seeds are only read.
    cargo +nightly fuzz run --fuzz-dir fuzz "$target" "$work" "fuzz/corpus/$target" -- \
      -max_total_time="$FUZZ_SECONDS" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1
    rm -rf "$work"
  done
}

run_asan() {
  need_nightly
  echo "== C API tests under AddressSanitizer/LeakSanitizer"
  # The soaks' resident-memory bounds are skipped here: ASan's quarantine keeps
  # freed memory resident; LeakSanitizer is the leak check under it.
  # --target keeps build scripts and proc macros uninstrumented; own target dir
  # so the ordinary build cache is not rebuilt with other flags.
  RUSTFLAGS="-Zsanitizer=address" RUSTDOCFLAGS="-Zsanitizer=address" \
  ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1" \
  CARGO_TARGET_DIR=target/asan \
    cargo +nightly test --target "$HOST" --test fmi2_lifecycle --test fmi2_bad_input --test fmi2_divergence --test fmi2_fmu_state --test fmi2_instances --test fmi2_logging_and_steps --test fmi2_input_derivatives --test fmi2_fuzz_props --test soak \
      -- --skip long_instance_cycles --skip long_half_an_hour
}

run_valgrind() {
  command -v valgrind >/dev/null || { apt-get update -qq && apt-get install -y -qq valgrind; }
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
  cargo run --release --quiet --bin build_fmu >/dev/null
  echo "== fmpy tests under valgrind memcheck"
  log="$(mktemp)"
  # PYTHONMALLOC=malloc: memcheck sees every allocation. CPython 3.11 and its
  # extensions report their own uninitialised reads and exit-time leaks
  # (thousands, none through the FMU); so every error and "definitely lost"
  # record is counted, and a record with a frame in the FMU's library (an
  # fmi2* export or a tethered_aerostat function) fails the run.
  status=0
  PYTHONMALLOC=malloc valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite \
    --num-callers=40 --log-file="$log" \
    .venv/bin/python -m pytest tests/python/test_fmu.py -q -p no:cacheprovider \
      -k "validate_fmu_finds_no_problem or start_values_equal or variable_communication_step or reusing_one_instance" || status=$?
  [ "$status" -eq 0 ] || { echo "pytest under valgrind failed (exit $status)"; exit 1; }
  # Records are separated by "==PID== " lines; keep those that name the FMU.
  fmu_records="$(awk '/^==[0-9]+== $/ { if (rec ~ /(fmi2[A-Z]|tethered_aerostat|TetheredAerostat)/ && rec ~ /(Invalid|uninitialised|Conditional jump|definitely lost|Mismatched|overlap)/) { print rec; n++ } rec = ""; next } { rec = rec "\n" $0 } END { exit n > 0 }' "$log")" || {
    echo "$fmu_records" | head -100
    echo "valgrind: memory errors or definite leaks through the FMU; full log in $log"
    exit 1
  }
  grep -E "ERROR SUMMARY|definitely lost:" "$log" | sed 's/^/  interpreter total: /'
  echo "  errors and definite leaks with a frame in the FMU: 0"
  rm -f "$log"
}

for s in "${steps[@]}"; do
  case "$s" in
    fuzz) run_fuzz ;;
    asan) run_asan ;;
    valgrind) run_valgrind ;;
    *) echo "unknown step $s (fuzz, asan, valgrind)"; exit 2 ;;
  esac
done
echo "reliability: all passed"
