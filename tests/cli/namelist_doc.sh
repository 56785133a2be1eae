#!/usr/bin/env bash
# doc/namelist.md is what run/namelist_doc writes from this build's key table.
# Usage: namelist_doc.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 root=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$root/run/namelist_doc" "$build" "$work/namelist.md"
if ! diff -u "$root/doc/namelist.md" "$work/namelist.md"; then
  echo "doc/namelist.md is out of date: run run/namelist_doc" >&2
  exit 1
fi
echo "doc/namelist.md matches the key table"
