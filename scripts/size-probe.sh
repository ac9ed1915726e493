#!/usr/bin/env bash
# What linking grotto-runtime costs an intro, in bytes: with every operator, and with each
# sample's own operator set.
#
# Builds runtime/size-probe's two binaries with the `intro` profile (opt-level z, LTO,
# panic=abort, one codegen unit, stripped) and the runtime's default features off (no `std`,
# no `meta`, no `fast`): `grotto-size-probe` loads bytecode from stdin and runs it (every
# operator compiled in is reachable through the operator table), `grotto-size-probe-empty` has
# the same shape (std, stdin to stdout) without the runtime. The runtime's cost is the
# difference of their code (.text).
#
# Fails when:
# - the all-operator figure grows more than 2 KB past the one recorded in
#   runtime/size-probe/recorded-text-bytes (update that file in the commit that explains why;
#   a shrink of more than 2 KB asks for an update too, so the guard stays tight),
# - any operator or parameter name or label from runtime/src/ops/mod.rs is in the probe binary
#   but not in the baseline (names are `meta` only),
# - the probe does not run a tiny program, or a sample's probe gives other bits than the
#   all-operator probe on that sample,
# - GROTTO_MAX_TEXT_BYTES=N is set and the all-operator figure exceeds N.
#
# Usage: scripts/size-probe.sh                      (every operator, then every sample's set)
#        GROTTO_SIZE_PROBE_SAMPLES="rock cave" scripts/size-probe.sh   (only these samples;
#            "" for none). Each set is one more intro build, about 30 s.
#        GROTTO_SIZE_PROBE_FEATURES=grotto-runtime/meta scripts/size-probe.sh
#            (what `meta` would cost; the name check then fails, as it should)
# The samples' sets come from `grotto features` (built in the test profile, as CI's tests do).
set -euo pipefail
cd "$(dirname "$0")/.."

target="${CARGO_TARGET_DIR:-target}"
dir="$target/intro"
probe="$dir/grotto-size-probe"
empty="$dir/grotto-size-probe-empty"
recorded_file=runtime/size-probe/recorded-text-bytes
slack=2048

section() { size -A "$1" | awk -v s="$2" '$1 == s { print $2; found = 1 } END { if (!found) print 0 }'; }
file_size() { stat -c %s "$1"; }

# Builds the probe with cargo features "$1" (comma-separated, for the probe package).
build_probe() {
    # Only this package, so cargo does not unify the runtime's features with the workspace's.
    cargo build --quiet --locked --profile intro -p grotto-size-probe --bins \
        --no-default-features --features "$1"
}

features="all-ops${GROTTO_SIZE_PROBE_FEATURES:+,$GROTTO_SIZE_PROBE_FEATURES}"
build_probe "$features"
cp "$probe" "$dir/grotto-size-probe-all"
all="$dir/grotto-size-probe-all"

printf '| binary | file bytes | .text | .rodata | .data.rel.ro | .eh_frame |\n'
printf '| --- | ---: | ---: | ---: | ---: | ---: |\n'
for b in "$all" "$empty"; do
    printf '| %s | %d | %d | %d | %d | %d |\n' "$(basename "$b")" "$(file_size "$b")" \
        "$(section "$b" .text)" "$(section "$b" .rodata)" "$(section "$b" .data.rel.ro)" \
        "$(section "$b" .eh_frame)"
done
file_diff=$(( $(file_size "$all") - $(file_size "$empty") ))
text_diff=$(( $(section "$all" .text) - $(section "$empty" .text) ))
printf '| **runtime (difference)** | **%d** | **%d** | %d | %d | %d |\n' "$file_diff" "$text_diff" \
    $(( $(section "$all" .rodata) - $(section "$empty" .rodata) )) \
    $(( $(section "$all" .data.rel.ro) - $(section "$empty" .data.rel.ro) )) \
    $(( $(section "$all" .eh_frame) - $(section "$empty" .eh_frame) ))
echo
echo "runtime with every operator: $text_diff bytes of x86-64 code (.text), $file_diff bytes of file (goal: code <= 32768)"

status=0

# Smoke run: `size2 4 4; constant (default grey); output` must give 4*4 RGBA f32 = 256 bytes,
# and empty input must be refused with exit code 2.
out_len=$(printf 'GRT\x01\x01\x06\x02\x02\x14\x80\x80\x80\xff\x01' | "$all" | wc -c)
if [[ "$out_len" != 256 ]]; then
    echo "FAIL: the probe wrote $out_len bytes for a 4x4 constant, expected 256"
    status=1
fi
set +e
"$all" </dev/null >/dev/null
code=$?
set -e
if [[ "$code" != 2 ]]; then
    echo "FAIL: the probe exited $code on empty input, expected 2"
    status=1
fi

# Names: every single-line meta!("...") string of the operator list (operator and parameter
# names, labels, docs) of 4+ characters. Rust strings are not NUL-terminated, so they can sit
# inside longer printable runs: match substrings, and ignore the ones the baseline (std) has too.
# Panic locations name source files (runtime/src/ops/perlin.rs); those are paths, not editor text.
strings -n 3 "$all" | sed -E 's#[A-Za-z0-9_./-]+\.rs##g' >"$dir/probe.strings"
strings -n 3 "$empty" >"$dir/empty.strings"
leaked=()
while IFS= read -r name; do
    [[ ${#name} -ge 4 ]] || continue
    if grep -qF -- "$name" "$dir/probe.strings" && ! grep -qF -- "$name" "$dir/empty.strings"; then
        leaked+=("$name")
    fi
done < <(grep -oP 'meta!\(\s*"\K[^"]+' runtime/src/ops/mod.rs | sort -u; printf '%s\n' perlin voronoi 'Perlin fBm')
if (( ${#leaked[@]} > 0 )); then
    echo "FAIL: operator names or labels are linked (the intro build must not have meta):"
    printf '  %s\n' "${leaked[@]}"
    status=1
else
    echo "no operator names or labels in the probe binary"
fi

recorded=$(tr -dc '0-9' <"$recorded_file")
if (( text_diff > recorded + slack )); then
    echo "FAIL: the runtime's code grew to $text_diff bytes, more than $slack past the $recorded recorded in $recorded_file"
    status=1
elif (( text_diff + slack < recorded )); then
    echo "FAIL: the runtime's code shrank to $text_diff bytes, more than $slack below the $recorded recorded in $recorded_file: record the new figure"
    status=1
else
    echo "within $slack bytes of the $recorded recorded in $recorded_file"
fi
if [[ -n "${GROTTO_MAX_TEXT_BYTES:-}" ]] && (( text_diff > GROTTO_MAX_TEXT_BYTES )); then
    echo "FAIL: the runtime's code is $text_diff bytes, over GROTTO_MAX_TEXT_BYTES=$GROTTO_MAX_TEXT_BYTES"
    status=1
fi

# Each sample's own operator set: build, measure, and check it gives the all-operator bits.
if [[ -z "${GROTTO_SIZE_PROBE_SAMPLES+set}" ]]; then
    samples=$(cd samples && ls -- *.json | sed 's/\.json$//')
else
    samples=$GROTTO_SIZE_PROBE_SAMPLES
fi
if [[ -n "$samples" ]]; then
    cargo build --quiet --locked --workspace --bin grotto --profile test
    grotto="$target/debug/grotto"
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
    echo
    printf '| sample | operators | runtime .text | file bytes |\n| --- | ---: | ---: | ---: |\n'
    for s in $samples; do
        "$grotto" compile "samples/$s.json" -o "$work/$s.gbc" >/dev/null
        set_features=$("$grotto" features "$work/$s.gbc")
        build_probe "$set_features"
        n=$(tr ',' '\n' <<<"$set_features" | grep -c .)
        printf '| %s | %d | %d | %d |\n' "$s" "$n" \
            $(( $(section "$probe" .text) - $(section "$empty" .text) )) \
            $(( $(file_size "$probe") - $(file_size "$empty") ))
        if ! cmp -s <("$probe" <"$work/$s.gbc") <("$all" <"$work/$s.gbc"); then
            echo "FAIL: $s gives other bits with only its operators than with every operator"
            status=1
        fi
    done
fi
exit $status
