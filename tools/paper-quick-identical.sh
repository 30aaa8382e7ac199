#!/usr/bin/env bash
# Check that a refactor changed no result: run `paper --quick` with the binary of BASE (a git
# revision, default HEAD) and with the working tree's, and compare every output file byte for
# byte, except what records wall-clock time (timing.json, the timing lines of summary.md and the
# elapsed-time fields of the manifests).
#
#   tools/paper-quick-identical.sh [BASE] [-- extra paper flags]
#
# The base binary is built once per revision into target/base-<rev>/ (a separate target dir, so
# the working tree's incremental build is untouched). Outputs go to runs/identical/.
set -euo pipefail
root=$(git rev-parse --show-toplevel)
cd "$root"
base=${1:-HEAD}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
rev=$(git rev-parse --short=12 "$base")
bin_dir="$root/target/base-$rev"
if [ ! -x "$bin_dir/windarena" ]; then
  src=$(mktemp -d)
  git worktree add -q --detach "$src/w" "$rev"
  echo "building $rev into $bin_dir" >&2
  (cd "$src/w" && CARGO_TARGET_DIR="$root/target/base-build" cargo build --release -q -p windarena)
  mkdir -p "$bin_dir"
  cp "$root/target/base-build/release/windarena" "$bin_dir/"
  git worktree remove --force "$src/w"
  rm -rf "$src"
fi
cargo build --release -q -p windarena
out="$root/runs/identical"
key=$(echo "$rev $*" | cksum | cut -d' ' -f1)
mkdir -p "$out"
# The base's outputs are kept per revision and flags: a second check reruns only the new side.
if [ ! -f "$out/base-$key/summary.md" ]; then
  rm -rf "$out/base-$key"
  "$bin_dir/windarena" paper --quick --out "$out/base-$key" "$@" >"$out/base-$key.log" 2>&1
fi
rm -rf "$out/new"
"$root/target/release/windarena" paper --quick --out "$out/new" "$@" >"$out/new.log" 2>&1
# What may differ is wall-clock time: timing.json, every `*wall_s*` field and column, and the
# seconds quoted in summary.md.
python3 - "$out/base-$key" "$out/new" "$rev" <<'PY'
import csv, io, os, re, sys
base, new, rev = sys.argv[1:4]
def files(d):
    return {os.path.relpath(os.path.join(r, f), d) for r, _, fs in os.walk(d) for f in fs}
def norm(path):
    if path.endswith("timing.json"):
        return b"(timing)"
    data = open(path, "rb").read()
    if path.endswith(".json"):
        return re.sub(rb'("[a-z_]*wall_s[a-z_]*": *)[-0-9.e]+', rb"\1_", data)
    if path.endswith(".csv"):
        rows = list(csv.reader(io.StringIO(data.decode())))
        if rows:
            keep = [i for i, h in enumerate(rows[0]) if "wall_s" not in h]
            rows = [[r[i] for i in keep if i < len(r)] for r in rows]
        return repr(rows).encode()
    if path.endswith("summary.md"):
        text = data.decode()
        text = re.sub(r"Wall time per replicate.*?(?=\n## )", "", text, flags=re.S)
        return re.sub(r"[0-9.]+ s\b", "T s", text).encode()
    return data
a, b = files(base), files(new)
bad = sorted(f"only in one run: {f}" for f in a ^ b)
bad += [f"differs: {f}" for f in sorted(a & b) if norm(os.path.join(base, f)) != norm(os.path.join(new, f))]
print("\n".join(bad) if bad else f"identical: {len(a)} files of paper --quick ({rev} vs the working tree)")
sys.exit(1 if bad else 0)
PY
