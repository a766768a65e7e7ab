#!/usr/bin/env bash
# The full-length soaks of tests/soak.rs (run before each release; minutes):
# 100 000 instance cycles with resident memory flat, one simulated day of
# scenario A on RK4(3). The short variants run in every `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/time -v cargo test --release --test soak -- --ignored --nocapture --test-threads=1 soak_ 2>&1 \
  | grep -E "^(test |[0-9]+ cycles|one day|gust)|Maximum resident|Elapsed|test result"
