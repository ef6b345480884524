#!/usr/bin/env bash
# Builds a benchmark's clip folder from local copies of its sources (docs/benchmark.md):
#   benchmarks/build_clips.sh MANIFEST SOURCES OUT
# MANIFEST  a manifest with source_repo, source_commit, source_path and sha256 columns
# SOURCES   a folder of git repositories, one per source, named owner+name or owner/name
#           (a clone or a bare mirror; each must hold the manifest's commit)
# OUT       the clip folder to fill: OUT/<path> for every row (the manifest's path column)
# A row whose source is "debian:<package>" is copied from source_path (the package's file).
# Every clip is checked against its sha256; a clip already there with the right bytes is kept.
# Rows that cannot be built are listed and counted; the exit code is 1 when any failed.
# Nothing is downloaded: fetch the repositories yourself (e.g. git clone --mirror).
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 MANIFEST SOURCES OUT" >&2; exit 2; }
manifest=$1 sources=$2 out=$3
[ -f "$manifest" ] || { echo "$manifest: no such manifest" >&2; exit 2; }

git_dir_of() {  # owner/name → a git dir under $sources, or nothing
  local repo=$1 d
  for d in "$sources/${repo/\//+}/repo" "$sources/${repo/\//+}" "$sources/$repo" "$sources/${repo#*/}"; do
    [ -d "$d" ] || continue
    if git --git-dir="$d" rev-parse --git-dir >/dev/null 2>&1; then echo "$d"; return; fi
    if git --git-dir="$d/.git" rev-parse --git-dir >/dev/null 2>&1; then echo "$d/.git"; return; fi
  done
}

built=0 kept=0 failed=0
header=""
while IFS= read -r line || [ -n "$line" ]; do  # a last line without a newline counts
  line=${line%$'\r'}                            # CRLF manifests
  [[ -z "$line" || "$line" == \#* ]] && continue
  # A tab is whitespace to read, which would merge empty cells: split on a non-space byte.
  IFS=$'\x1f' read -r -a cells <<<"${line//$'\t'/$'\x1f'}"
  if [ -z "$header" ]; then
    header=1
    for i in "${!cells[@]}"; do
      [[ "${cells[$i]}" =~ ^[a-z_0-9]+$ ]] || { echo "$manifest: header column \"${cells[$i]}\" is not a plain name" >&2; exit 2; }
      declare "col_${cells[$i]}=$i"
    done
    for c in path sha256 source_repo source_commit source_path; do
      v="col_$c"; [ -n "${!v:-}" ] || { echo "$manifest: no $c column" >&2; exit 2; }
    done
    continue
  fi
  path=${cells[$col_path]} sha=${cells[$col_sha256]} repo=${cells[$col_source_repo]}
  commit=${cells[$col_source_commit]} src=${cells[$col_source_path]}
  sha=${sha,,}
  if [[ "$path" == /* || "/$path/" == */../* ]]; then
    echo "FAIL $path: a clip path must stay inside OUT (no leading /, no ..)"; failed=$((failed + 1)); continue
  fi
  dst="$out/$path"
  if [ -f "$dst" ] && [ "$(sha256sum "$dst" | cut -d' ' -f1)" = "$sha" ]; then kept=$((kept + 1)); continue; fi
  mkdir -p "$(dirname "$dst")"
  tmp="$dst.part"
  if [[ "$repo" == debian:* ]]; then
    cp -- "$src" "$tmp" 2>/dev/null ||
      { echo "FAIL $path: $src not found (install ${repo#debian:})"; rm -f "$tmp"; failed=$((failed + 1)); continue; }
  else
    gd=$(git_dir_of "$repo")
    if [ -z "$gd" ]; then echo "FAIL $path: no copy of $repo under $sources"; failed=$((failed + 1)); continue; fi
    git --git-dir="$gd" show "$commit:$src" >"$tmp" 2>/dev/null ||
      { echo "FAIL $path: $repo has no $src at $commit"; rm -f "$tmp"; failed=$((failed + 1)); continue; }
  fi
  got=$(sha256sum "$tmp" | cut -d' ' -f1)
  if [ "$got" != "$sha" ]; then
    echo "FAIL $path: sha256 $got, the manifest says $sha"; rm -f "$tmp"; failed=$((failed + 1)); continue
  fi
  mv -f "$tmp" "$dst"
  built=$((built + 1))
done <"$manifest"
echo "$manifest: $built clips built, $kept already there, $failed failed → $out"
[ "$failed" -eq 0 ]
