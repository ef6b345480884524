#!/usr/bin/env bash
# benchmarks/build_clips.sh against a git repository made here: a clip is taken from its commit
# and checked against its sha256; a wrong sha256, a missing source, a path escaping OUT and a
# missing file fail those rows only (exit 1); a second run keeps what is there (exit 0).
set -euo pipefail
script=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

git init -q "$tmp/src/owner+clips"
printf 'not really a video\n' >"$tmp/src/owner+clips/a.mp4"
git -C "$tmp/src/owner+clips" add a.mp4
git -C "$tmp/src/owner+clips" -c user.email=t@t -c user.name=t commit -qm clip
commit=$(git -C "$tmp/src/owner+clips" rev-parse HEAD)
sha=$(sha256sum "$tmp/src/owner+clips/a.mp4" | cut -d' ' -f1)
printf 'local file\n' >"$tmp/local.avi"
local_sha=$(sha256sum "$tmp/local.avi" | cut -d' ' -f1)

# CRLF line ends, an empty event cell, no newline after the last row.
{
  printf '# a comment\r\n'
  printf 'id\tpath\tlabel\tevent_start_s\tsha256\tsource_repo\tsource_commit\tsource_path\r\n'
  printf 'a\tset/a.mp4\tfall\t\t%s\towner/clips\t%s\ta.mp4\r\n' "${sha^^}" "$commit"
  printf 'b\tset/b.mp4\tfall\t\t%s\towner/clips\t%s\ta.mp4\r\n' "$(printf 0%.0s {1..64})" "$commit"
  printf 'c\tset/c.mp4\tnormal\t\t%s\towner/none\t%s\ta.mp4\r\n' "$sha" "$commit"
  printf 'd\t../d.mp4\tnormal\t\t%s\towner/clips\t%s\ta.mp4\r\n' "$sha" "$commit"
  printf 'e\tset/e.avi\tnormal\t\t%s\tdebian:pkg\t1\t%s\r\n' "$local_sha" "$tmp/local.avi"
  printf 'f\tset/f.avi\tnormal\t\t%s\tdebian:pkg\t1\t%s' "$local_sha" "$tmp/missing.avi"
} >"$tmp/m.tsv"

set +e
out=$(bash "$script" "$tmp/m.tsv" "$tmp/src" "$tmp/out" 2>&1)
rc=$?
set -e
echo "$out"
[ "$rc" -eq 1 ] || fail "exit $rc, expected 1 (rows failed)"
cmp -s "$tmp/out/set/a.mp4" "$tmp/src/owner+clips/a.mp4" || fail "clip a not built from its commit"
cmp -s "$tmp/out/set/e.avi" "$tmp/local.avi" || fail "clip e not copied from its package path"
for row in "set/b.mp4: sha256" "set/c.mp4: no copy of owner/none" "../d.mp4: a clip path must stay inside OUT" "set/f.avi:"; do
  grep -qF "FAIL $row" <<<"$out" || fail "no failure reported for $row"
done
[ ! -e "$tmp/out/set/b.mp4" ] && [ ! -e "$tmp/out/set/b.mp4.part" ] || fail "a clip with the wrong bytes was kept"
[ ! -e "$tmp/d.mp4" ] || fail "a path escaped OUT"
grep -qF "2 clips built, 0 already there, 4 failed" <<<"$out" || fail "wrong counts"

# The good rows alone: a second run keeps both and succeeds.
grep -v -e $'^b\t' -e $'^c\t' -e $'^d\t' -e $'^f\t' "$tmp/m.tsv" >"$tmp/good.tsv"
out=$(bash "$script" "$tmp/good.tsv" "$tmp/src" "$tmp/out" 2>&1) || fail "second run failed: $out"
grep -qF "0 clips built, 2 already there, 0 failed" <<<"$out" || fail "second run: $out"
echo "build_clips.sh: ok"
