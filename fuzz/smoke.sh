#!/usr/bin/env bash
# Smoke run of the libFuzzer targets for the TOML loaders (robot files, scenario files) on the
# stable toolchain: cargo-fuzz needs `-Zsanitizer=address`, which RUSTC_BOOTSTRAP=1 unlocks.
#
#   fuzz/smoke.sh                    # every target, 30 s each
#   FUZZ_SECONDS=300 fuzz/smoke.sh scenario_file
#   FUZZ_SANITIZER=none fuzz/smoke.sh   # where AddressSanitizer is unavailable
#
# The fixtures seed each run without being copied: libFuzzer reads every corpus directory it
# is given and writes new inputs only to the first one, a fresh folder under fuzz/target/.
# A crash (panic, failed assertion, sanitizer report, timeout, out-of-memory) leaves its input
# in fuzz/artifacts/<target>/ and makes the script exit non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${FUZZ_SECONDS:-30}
sanitizer=${FUZZ_SANITIZER:-address}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(robot_file scenario_file)
fi

seeds_for() {
    case "$1" in
        robot_file) echo fixtures/robots fixtures/invalid ;;
        # libFuzzer reads corpus folders recursively, so this includes local-minima/ and the
        # malformed corpus invalid/.
        scenario_file) echo fixtures/scenarios ;;
        *) echo "smoke.sh: unknown target $1" >&2; return 1 ;;
    esac
}

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install --locked cargo-fuzz
fi

export RUSTC_BOOTSTRAP=1
work=fuzz/target/smoke
mkdir -p "$work"
failed=()
summary=()
for t in "${targets[@]}"; do
    read -r -a seeds <<<"$(seeds_for "$t")"
    corpus="$work/corpus-$t"
    rm -rf "$corpus"
    mkdir -p "$corpus"
    log="$work/$t.log"
    printf -- '-- %s: %ss, sanitizer %s, seeds %s\n' "$t" "$seconds" "$sanitizer" "${seeds[*]}"
    status=0
    cargo fuzz run --sanitizer "$sanitizer" --target-dir fuzz/target "$t" "$corpus" "${seeds[@]}" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 2>&1 | tee "$log" ||
        status=$?
    runs=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | tail -n 1 || true)
    cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1 || true)
    corpus_files=$(find "$corpus" -type f | wc -l)
    if [ "$status" -ne 0 ] || [ -z "$runs" ]; then
        failed+=("$t")
        summary+=("$t: FAILED (exit $status) ${runs:-no 'Done' line}; ${cov:-no coverage}; log $log; crash inputs in fuzz/artifacts/$t/")
    else
        summary+=("$t: ${runs}(s); ${cov}; $corpus_files new corpus inputs")
    fi
done

printf '\n== fuzz smoke summary ==\n'
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -ne 0 ]; then
    printf 'fuzz smoke: %s failed\n' "${failed[*]}" >&2
    exit 1
fi
