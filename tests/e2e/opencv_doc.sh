# Sourced by the real-data tests: opencv_doc_fetch FILE... puts those files of Debian's
# opencv-doc examples/data into $cache (outside the repository), extracting only them
# from the (large) package. Exits 77 (skipped) when the package cannot be had.
cache=${SKYGRAPH_DATA_CACHE:-/var/cache/skygraph}/opencv-doc
opencv_doc_fetch() {
  local missing=() f
  for f in "$@"; do [ -s "$cache/$f" ] || missing+=("$f"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  mkdir -p "$cache" || { echo "SKIP: cannot create $cache"; exit 77; }
  local tmp
  tmp=$(mktemp -d)
  if ! (cd "$tmp" && timeout 300 apt-get download opencv-doc > /dev/null 2>&1); then
    (apt-get update -qq > /dev/null 2>&1 && cd "$tmp" && timeout 300 apt-get download opencv-doc > /dev/null 2>&1) ||
      { rm -rf "$tmp"; echo "SKIP: apt-get download opencv-doc failed (no network or package)"; exit 77; }
  fi
  local data=./usr/share/doc/opencv-doc/examples/data
  dpkg-deb --fsys-tarfile "$tmp"/opencv-doc_*.deb | tar -x -C "$tmp" "${missing[@]/#/$data/}" ||
    { rm -rf "$tmp"; echo "SKIP: ${missing[*]} not in opencv-doc"; exit 77; }
  for f in "${missing[@]}"; do mv "$tmp/$data/$f" "$cache/$f"; done
  rm -rf "$tmp"
}
