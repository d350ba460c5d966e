#!/usr/bin/env bash
# Runs every fuzz target of tests/fuzz for SECONDS each (default 60) on the stable toolchain, in
# libFuzzer's sanitizer-free mode (`-s none`). Prints, per target, the executions and whether it
# found a crash; exits non-zero if any target crashed (or failed to build or run).
#
#   bash tests/fuzz/run.sh [SECONDS] [TARGET...]
#
# The committed seed corpora (tests/fuzz/corpus/<target>/) are only read: what a run discovers goes
# to tests/fuzz/target/run-corpus/<target>/, and its logs to tests/fuzz/run-logs/<target>.log (both
# ignored by git). A crash leaves its input in tests/fuzz/artifacts/<target>/; reproduce it with
#   cargo fuzz run --fuzz-dir tests/fuzz -s none <target> tests/fuzz/artifacts/<target>/crash-…
# Not run by CI. Installs cargo-fuzz 0.13 if it is missing.
set -uo pipefail

seconds="${1:-60}"
shift || true
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
    echo "usage: bash tests/fuzz/run.sh [SECONDS] [TARGET...]  (SECONDS a whole number > 0; got '$seconds')" >&2
    exit 2
fi

fuzz_dir="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$fuzz_dir/../.." && pwd)"
cd "$root" || exit 2

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "== installing cargo-fuzz 0.13 (cargo install)"
    cargo install cargo-fuzz --version '^0.13' --locked || { echo "cannot install cargo-fuzz" >&2; exit 2; }
fi
echo "== $(cargo fuzz --version | head -n 1), $(rustc --version)"

if [ "$#" -gt 0 ]; then
    targets=("$@")
else
    mapfile -t targets < <(cargo fuzz list --fuzz-dir "$fuzz_dir")
fi

echo "== building ${targets[*]} (release, -s none)"
if ! cargo fuzz build --fuzz-dir "$fuzz_dir" -s none; then
    echo "the fuzz targets did not build" >&2
    exit 2
fi

mkdir -p "$fuzz_dir/run-logs"
failed=0
summary=()
for target in "${targets[@]}"; do
    log="$fuzz_dir/run-logs/$target.log"
    scratch="$fuzz_dir/target/run-corpus/$target"
    mkdir -p "$scratch" "$fuzz_dir/corpus/$target"
    args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1)
    [ -f "$fuzz_dir/$target.dict" ] && args+=(-dict="$fuzz_dir/$target.dict")
    echo "== $target: ${seconds} s (log: ${log#"$root"/})"
    # New inputs go to the scratch folder (the first one given); the seeds are read only.
    cargo fuzz run --fuzz-dir "$fuzz_dir" -s none "$target" "$scratch" "$fuzz_dir/corpus/$target" -- "${args[@]}" >"$log" 2>&1
    status=$?
    execs="$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*$')"
    [ -n "$execs" ] || execs="$(grep -oE '^#[0-9]+' "$log" | tail -n 1 | tr -d '#')"
    [ -n "$execs" ] || execs="?"
    artifact="$(grep -oE 'Test unit written to [^ ]+' "$log" | tail -n 1 | sed 's/^Test unit written to //')"
    if [ "$status" -eq 0 ]; then
        result="no crash"
    else
        failed=1
        if grep -qE 'deadly signal|panicked|ERROR: libFuzzer|SUMMARY: libFuzzer' "$log"; then
            result="CRASH${artifact:+: $artifact}"
        else
            result="FAILED to run (exit $status)"
        fi
        grep -m 3 -E "panicked at|thread '.*' .*panicked" -A 2 "$log" | sed 's/^/    /'
    fi
    line="$(printf '%-16s %12s executions   %s' "$target" "$execs" "$result")"
    summary+=("$line")
    echo "$line"
done

echo "== summary (${seconds} s per target)"
printf '%s\n' "${summary[@]}"
if [ "$failed" -ne 0 ]; then
    echo "at least one target crashed or failed: see the logs in ${fuzz_dir#"$root"/}/run-logs/" >&2
    exit 1
fi
