#!/usr/bin/env bash
# Prints the folder cargo builds this workspace into: `target/` unless
# CARGO_TARGET_DIR (or a cargo config) says otherwise. Used by submit.sh to find the
# runner it built (clusters often move build folders to scratch).
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
echo "${dir:-$PWD/target}"
