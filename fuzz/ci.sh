#!/usr/bin/env bash
# Fuzz every file reader of tofu for a bounded time, from the corpus kept in fuzz/corpus.
#
#   fuzz/ci.sh [TARGET ...]          all targets when none is named
#
# Environment:
#   FUZZ_SECONDS        seconds of fuzzing per target (default 30)
#   FUZZ_JOBS           targets fuzzed at once (default: the number of cores)
#   FUZZ_ARTIFACTS      where crashing inputs are kept (default fuzz/artifacts, git-ignored)
#   FUZZ_UPDATE_CORPUS  1: after fuzzing, replace fuzz/corpus/TARGET by a minimal set of inputs
#                       with the coverage of the old corpus, the seeds and what this run found
#   FUZZ_SANITIZER      none (default) or address: AddressSanitizer too, through the nightly-only
#                       -Zsanitizer that RUSTC_BOOTSTRAP=1 unlocks on stable (about a quarter more
#                       build time, four to six times fewer runs; built in TARGET_DIR/asan)
#   CARGO_TARGET_DIR    build folder (default fuzz/target, git-ignored)
#
# Needs only a stable Rust toolchain and a C++ compiler (libfuzzer-sys compiles libFuzzer). The
# targets are built with cargo directly, with libFuzzer's coverage instrumentation and, by
# default, without AddressSanitizer: the readers have no unsafe code, stable rustc builds them
# so without any nightly flag, and a build from scratch took about two minutes here. Allocations stay bounded all
# the same: every target links the capped allocator of fuzz/common. The corpus is fuzzed from a
# copy, so the checkout stays as it was.
# Exit status: 0 when every target ran its time without a crash; 1 otherwise, after printing, for
# each crash, the saved input's path, its bytes and the command that reproduces it; 2 for an
# unknown target or a bad setting.
set -euo pipefail

fuzz_dir=$(cd "$(dirname "$0")" && pwd)
cd "$fuzz_dir"

all_targets=(read_function read_diagram_csv read_vts read_pairs read_landmarks read_off read_ply read_obj)
seconds=${FUZZ_SECONDS:-30}
parallel=${FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}
artifacts=${FUZZ_ARTIFACTS:-$fuzz_dir/artifacts}
update_corpus=${FUZZ_UPDATE_CORPUS:-0}
sanitizer=${FUZZ_SANITIZER:-none}
target_dir=${CARGO_TARGET_DIR:-$fuzz_dir/target}

die() { echo "fuzz/ci.sh: $*" >&2; exit 2; }
[[ $seconds =~ ^[1-9][0-9]*$ ]] || die "FUZZ_SECONDS must be a positive whole number of seconds, not '$seconds'"
[[ $parallel =~ ^[1-9][0-9]*$ ]] || die "FUZZ_JOBS must be a positive whole number, not '$parallel'"
[[ $update_corpus =~ ^[01]$ ]] || die "FUZZ_UPDATE_CORPUS must be 0 or 1, not '$update_corpus'"
[[ $sanitizer =~ ^(none|address)$ ]] || die "FUZZ_SANITIZER must be none or address, not '$sanitizer'"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] || die "unknown target '$t' (the targets: ${all_targets[*]})"
done
command -v c++ >/dev/null || command -v g++ >/dev/null || command -v clang++ >/dev/null \
  || die "no C++ compiler (c++, g++ or clang++): libfuzzer-sys compiles libFuzzer with one"

# The fuzz workspace is not a member of the main one; its lock file (git-ignored) starts from the
# main workspace's, so the readers are fuzzed with the dependency versions tofu ships with, and
# only the fuzzing crates (libfuzzer-sys and its build dependencies) are resolved here.
cp ../Cargo.lock Cargo.lock

# The flags of `cargo fuzz build --sanitizer none`, without its `-C codegen-units=1`,
# `-C link-dead-code` and debug info, which only cost build time here. --target keeps them off
# build scripts and procedural macros. The `ci` profile (Cargo.toml) sets opt-level 1 and turns
# on overflow checks and debug assertions.
host=$(rustc -vV | sed -n 's/^host: //p')
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cllvm-args=-sanitizer-coverage-stack-depth \
--cfg fuzzing"
if [ "$sanitizer" = address ]; then
  export RUSTC_BOOTSTRAP=1 RUSTFLAGS="$RUSTFLAGS -Zsanitizer=address"
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_odr_violation=0"
  target_dir=$target_dir/asan
fi
echo "== fuzz: building ${#targets[@]} targets ($host, profile ci, sanitizer $sanitizer)"
build_start=$SECONDS
bin_args=()
for t in "${targets[@]}"; do bin_args+=(--bin "$t"); done
cargo build --workspace --profile ci --target "$host" --target-dir "$target_dir" "${bin_args[@]}"
echo "   built in $((SECONDS - build_start)) s"
bin_dir=$target_dir/$host/ci

work=$(mktemp -d "${TMPDIR:-/tmp}/tofu-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT

# Fuzz one target: its corpus and seeds copied to $work/TARGET, crashes saved to
# $artifacts/TARGET, libFuzzer's log to $work/TARGET.log, its exit status to $work/TARGET.rc.
run_target() {
  local t=$1 rc=0
  mkdir -p "$work/$t" "$artifacts/$t"
  touch "$work/$t.start"
  for src in corpus seeds; do
    if [ -d "$src/$t" ]; then cp -R "$src/$t/." "$work/$t/"; fi
  done
  # -timeout: an input that takes 10 s is a hang; -max_len: inputs of at most 4 KB (the cap on
  # single allocations in fuzz/common is 64 MiB, so a block that size comes from a declared count);
  # the outer timeout catches a libFuzzer that does not stop.
  timeout -k 10 $((seconds + 120)) "$bin_dir/$t" -max_total_time="$seconds" -timeout=10 \
    -max_len=4096 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/$t/" \
    "$work/$t" >"$work/$t.log" 2>&1 || rc=$?
  echo "$rc" >"$work/$t.rc"
}

echo "== fuzz: ${#targets[@]} targets, ${seconds} s each, ${parallel} at a time"
run_start=$SECONDS
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  run_target "$t" &
done
wait
echo "   ran in $((SECONDS - run_start)) s"

failed=()
for t in "${targets[@]}"; do
  rc=$(cat "$work/$t.rc" 2>/dev/null || echo "unknown (the run did not finish)")
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log" 2>/dev/null | tail -1)
  cov=$(grep -E '^#[0-9]+' "$work/$t.log" | tail -1 | grep -oE 'cov: [0-9]+ ft: [0-9]+' || true)
  printf '   %-17s %10s runs  %s  corpus %s inputs  exit %s\n' "$t" "${runs:-?}" \
    "${cov:-cov: ?}" "$(find "$work/$t" -type f | wc -l)" "$rc"
  if [ "$rc" != 0 ]; then
    failed+=("$t")
    echo "---- $t failed; the end of libFuzzer's log:"
    grep -vE '^ +[0-9]+: |^ +at ' "$work/$t.log" | tail -25
    find "$artifacts/$t" -type f -newer "$work/$t.start" | sort | while read -r f; do
      echo "---- saved input: $f ($(stat -c %s "$f") bytes); reproduce with: $bin_dir/$t $f"
      od -A d -c "$f" | head -40
    done
  elif [ "$update_corpus" = 1 ]; then
    # The committed corpus, the seeds and the new inputs, reduced to a small set of inputs that
    # reaches every edge they reach: -set_cover_merge=1 keeps fewer inputs than -merge=1, and
    # -use_counters=0 asks for every edge, not every hit count of every edge (which a few
    # seconds of fuzzing find again), so the corpus stays a few KB.
    fresh=$work/$t.merged
    mkdir -p "$fresh"
    "$bin_dir/$t" -set_cover_merge=1 -use_counters=0 -max_len=4096 "$fresh" "$work/$t" \
      >"$work/$t.merge.log" 2>&1
    rm -rf "corpus/$t"
    mkdir -p "corpus/$t"
    cp -R "$fresh/." "corpus/$t/"
    echo "   corpus/$t: $(find "corpus/$t" -type f | wc -l) inputs, $(cat "corpus/$t"/* | wc -c) bytes"
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz/ci.sh: ${#failed[@]} target(s) failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crash in ${#targets[@]} targets"
