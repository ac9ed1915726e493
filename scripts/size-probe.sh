#!/usr/bin/env bash
# What linking grotto-runtime with every operator costs an intro, in bytes.
#
# Builds runtime/size-probe's two binaries with the `intro` profile (opt-level z, LTO,
# panic=abort, one codegen unit, stripped) and the runtime's default features off (no `std`,
# no `meta`): `grotto-size-probe` loads bytecode from stdin and runs it (every operator is
# reachable through the operator table), `grotto-size-probe-empty` has the same shape (std,
# stdin to stdout) without the runtime. Prints both sizes and their difference, smoke-runs the
# probe on a tiny program, and fails if any operator or parameter name or label from
# runtime/src/ops/mod.rs is in the probe binary but not in the baseline (names are `meta` only).
#
# Usage: scripts/size-probe.sh            (report only)
#        GROTTO_MAX_TEXT_BYTES=32768 scripts/size-probe.sh   (also fail if .text grew more)
#        GROTTO_SIZE_PROBE_FEATURES=grotto-runtime/meta scripts/size-probe.sh
#            (what `meta` would cost; the name check then fails, as it should)
set -euo pipefail
cd "$(dirname "$0")/.."

# Only this package, so cargo does not unify the runtime's features with the benchmarks' ones.
features=()
if [[ -n "${GROTTO_SIZE_PROBE_FEATURES:-}" ]]; then
    features=(--features "$GROTTO_SIZE_PROBE_FEATURES")
fi
cargo build --quiet --locked --profile intro -p grotto-size-probe --bins "${features[@]}"
dir="${CARGO_TARGET_DIR:-target}/intro"
probe="$dir/grotto-size-probe"
empty="$dir/grotto-size-probe-empty"

section() { size -A "$1" | awk -v s="$2" '$1 == s { print $2; found = 1 } END { if (!found) print 0 }'; }
file_size() { stat -c %s "$1"; }

printf '| binary | file bytes | .text | .rodata | .data.rel.ro | .eh_frame |\n'
printf '| --- | ---: | ---: | ---: | ---: | ---: |\n'
for b in "$probe" "$empty"; do
    printf '| %s | %d | %d | %d | %d | %d |\n' "$(basename "$b")" "$(file_size "$b")" \
        "$(section "$b" .text)" "$(section "$b" .rodata)" "$(section "$b" .data.rel.ro)" \
        "$(section "$b" .eh_frame)"
done
file_diff=$(( $(file_size "$probe") - $(file_size "$empty") ))
text_diff=$(( $(section "$probe" .text) - $(section "$empty" .text) ))
printf '| **runtime (difference)** | **%d** | **%d** | %d | %d | %d |\n' "$file_diff" "$text_diff" \
    $(( $(section "$probe" .rodata) - $(section "$empty" .rodata) )) \
    $(( $(section "$probe" .data.rel.ro) - $(section "$empty" .data.rel.ro) )) \
    $(( $(section "$probe" .eh_frame) - $(section "$empty" .eh_frame) ))
echo
echo "runtime with every operator: $text_diff bytes of x86-64 code (.text), $file_diff bytes of file (goal: code <= 32768)"

status=0

# Smoke run: `size2 4 4; constant (default grey); output` must give 4*4 RGBA f32 = 256 bytes,
# and empty input must be refused with exit code 2.
out_len=$(printf 'GRT\x01\x01\x06\x02\x02\x14\x80\x80\x80\xff\x01' | "$probe" | wc -c)
if [[ "$out_len" != 256 ]]; then
    echo "FAIL: the probe wrote $out_len bytes for a 4x4 constant, expected 256"
    status=1
fi
set +e
"$probe" </dev/null >/dev/null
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
strings -n 3 "$probe" | sed -E 's#[A-Za-z0-9_./-]+\.rs##g' >"$dir/probe.strings"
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

if [[ -n "${GROTTO_MAX_TEXT_BYTES:-}" ]] && (( text_diff > GROTTO_MAX_TEXT_BYTES )); then
    echo "FAIL: the runtime's code is $text_diff bytes, over GROTTO_MAX_TEXT_BYTES=$GROTTO_MAX_TEXT_BYTES"
    status=1
fi
exit $status
