#!/usr/bin/env bash
# Runs every command of the README's `anticipate learn` section, in order, as written (in a
# scratch folder holding a copy of examples/, with the release `anticipate` on the PATH),
# and fails if any fails. `cargo install` lines are skipped: the binary is built instead.
# CI runs it; so can anyone: docs/readme-commands.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
cargo build --release -q -p anticipate-cli
target=${CARGO_TARGET_DIR:-$root/target}
case "$target" in /*) ;; *) target=$root/$target ;; esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The sample logs, not the firmware example (nor its build folder).
tar -C "$root" --exclude=examples/cortex-m -cf - examples | tar -C "$work" -xf -

# The shell blocks of the section, from its heading to the next `## ` heading.
awk '
  /^## Learning from logs and pipes/ { section = 1; next }
  section && /^## / { section = 0 }
  section && /^```sh$/ { block = 1; next }
  section && block && /^```$/ { block = 0; next }
  section && block && !/^cargo install/ { print }
' README.md > "$work/commands.sh"
count=$(grep -c '^anticipate learn' "$work/commands.sh" || true)
[ "$count" -gt 0 ] || { echo "no anticipate learn command found in README.md"; exit 1; }

cd "$work"
PATH="$target/release:$PATH" bash -euo pipefail -x commands.sh > output.txt 2>&1 || {
  echo "a README command failed:"; cat output.txt; exit 1
}
echo "README: $count anticipate learn commands ran"
