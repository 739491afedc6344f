#!/usr/bin/env bash
# Builds the firmware, runs it under QEMU's mps2-an386 (Cortex-M4F), runs the same program on
# the host, and checks that they print the same bits; also that every NaN offered at step 2000
# was refused with the state unchanged, on the device as on the host. Exits non-zero on any
# difference, failed check or QEMU failure (including a timeout).
#
#   examples/cortex-m/check.sh            # from anywhere; CARGO_TARGET_DIR is honoured
set -euo pipefail
cd "$(dirname "$0")"

target=thumbv7em-none-eabihf
host=$(rustc -vV | sed -n 's/^host: //p')
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

fail() { printf 'check.sh: FAILED: %s\n' "$*" >&2; exit 1; }

command -v qemu-system-arm >/dev/null || fail "qemu-system-arm is not installed (apt-get install qemu-system-arm)"
qemu-system-arm -machine help | grep -q '^mps2-an386 ' || fail "this QEMU has no mps2-an386 machine"
echo "qemu: $(qemu-system-arm --version | head -n 1)"

# This crate is its own workspace, so the root's `cargo fmt --all` does not see it.
cargo fmt --check || fail "cargo fmt --check (run cargo fmt in examples/cortex-m)"
cargo build --release --locked --target "$target"
bin="${CARGO_TARGET_DIR:-target}/$target/release"

# The runner of .cargo/config.toml, spelt out so that the timeout and the exit status are ours.
qemu() {
    local status=0
    timeout 120 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 \
        -display none -serial none -monitor none \
        -semihosting-config enable=on,target=native \
        -kernel "$bin/$1" >"$out/$2" || status=$?
    [ "$status" -eq 0 ] || { cat "$out/$2"; fail "$1 under QEMU exited with status $status (124: timeout)"; }
}
qemu anticipate-cortex-m device.txt
qemu minimal device-minimal.txt

cargo run --release --locked --target "$host" --quiet >"$out/host.txt" || fail "the host run exited non-zero"
cargo run --release --locked --target "$host" --quiet --bin minimal >"$out/host-minimal.txt" ||
    fail "the host's minimal run exited non-zero"
cargo test --release --locked --target "$host" --lib --quiet

# Lines that only one side can write start with `device:` or `host:`; the rest must be equal.
grep -v '^device:' "$out/device.txt" >"$out/device-common.txt" || true
grep -v '^host:' "$out/host.txt" >"$out/host-common.txt" || true
lines=$(wc -l <"$out/device-common.txt")
# 3 reports and the end, 6 outputs each; ManyRewards' entries; 4 NaN lines; 4 closing lines.
[ "$(grep -c '^step [0-9]* paper .* 0x[0-9a-f]\{8\} ' "$out/device-common.txt")" -eq 18 ] &&
    [ "$(grep -c '^final paper .* 0x[0-9a-f]\{8\} ' "$out/device-common.txt")" -eq 6 ] &&
    grep -q '^final many 0 ' "$out/device-common.txt" &&
    grep -q '^trajectory .* fnv1a64 0x[0-9a-f]\{16\}$' "$out/device-common.txt" ||
    { cat "$out/device.txt"; fail "the firmware did not print every learned value"; }
diff -u "$out/host-common.txt" "$out/device-common.txt" || fail "the device's output differs from the host's"
echo "device and host: the same $lines lines (the learned values as f32 bits, the final states' fingerprints, one hash of every sample and state)"

# The learners' state takes the same bytes on both (usize differs, the state holds none).
diff <(sed -n 's/^device: size_of //p' "$out/device.txt") <(sed -n 's/^host: size_of //p' "$out/host.txt") ||
    fail "size_of differs between device and host"
[ "$(grep -c '^device: size_of ' "$out/device.txt")" -eq 9 ] || fail "the device printed no sizes"
echo "size_of, the same on device and host:"
sed -n 's/^host: size_of /  /p' "$out/host.txt"

# The minimal firmware learns the same bits as the full example, on both sides.
expected="minimal paper $(sed -n 's/^final paper [a-z_]* *0x\([0-9a-f]\{8\}\) .*/\1/p' "$out/host.txt" | tr '\n' ' ' | sed 's/ $//')"
for f in device-minimal host-minimal; do
    grep -qx "$expected" "$out/$f.txt" || { cat "$out/$f.txt"; fail "$f: expected '$expected'"; }
done
echo "minimal firmware, device and host: $expected"

for side in device host; do
    f="$out/$side.txt"
    grep -q '^nan refused with the state unchanged: 4 of 4$' "$f" || fail "$side: a NaN was not refused with the state unchanged"
    [ "$(grep -c '^nan .*: refused (.*); state unchanged (' "$f")" -eq 4 ] || fail "$side: expected 4 refused NaN lines"
    grep -q 'without output ends in the same states: yes$' "$f" || fail "$side: the run with the NaN ended elsewhere than the run without"
    ! grep -q 'FAILED' "$f" || fail "$side: the program reported a failure"
done
grep '^nan ' "$out/device.txt" | sed 's/^/device: /'
grep '^final paper desired_m\|^final many [0-9]' "$out/device.txt" | sed 's/^/device: /'
grep -h '^device:' "$out/device.txt" "$out/device-minimal.txt"

# Flash and RAM of the firmware, from its sections (llvm-size from rustup's llvm-tools).
size=$(find "$(rustc --print sysroot)" -name llvm-size -type f 2>/dev/null | head -n 1)
if [ -n "$size" ]; then
    for elf in anticipate-cortex-m minimal; do
        "$size" -A "$bin/$elf" | awk -v elf="$elf" '
            $1 == ".vector_table" || $1 == ".text" || $1 == ".rodata" { flash += $2 }
            $1 == ".data" { flash += $2; ram += $2 }
            $1 == ".bss" || $1 == ".uninit" { ram += $2 }
            $1 ~ /^\.(vector_table|text|rodata|data|bss|uninit)$/ { line = line sprintf(" %s %d", $1, $2) }
            END { printf "size %s:%s; flash %d bytes, static RAM %d bytes\n", elf, line, flash, ram }'
    done
else
    echo "size: llvm-size not found (rustup component add llvm-tools); sizes not printed"
fi
echo "check.sh: OK"
