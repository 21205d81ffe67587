# Sourced by scripts/setup (and its test). Bash.
#
# remove_stale_cmake_cache BUILD_DIR SOURCE_DIR
#
# A CMake cache remembers the source and build directories it was made for
# (CMAKE_HOME_DIRECTORY, CMAKE_CACHEFILE_DIR). In a copied or moved tree they
# name the old place and every `cmake -S . -B build` fails ("... is different
# than the directory ... where CMakeCache.txt was created"). Then the cache
# and CMakeFiles/ (objects and dependency files of the old paths) are removed
# so that cmake configures afresh; a cache of this tree is left alone.
# The physical path of directory $1; "" when $1 is empty or not a directory.
# Never fails (callers run under `set -e`).
_cmake_cache_physical() {
  [[ -n $1 ]] || return 0
  (cd "$1" 2>/dev/null && pwd -P) || true
}

remove_stale_cmake_cache() {
  local build=$1 source=$2
  local cache="$build/CMakeCache.txt" home cachedir here_source here_build
  [[ -f $cache ]] || return 0
  home=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$cache")
  cachedir=$(sed -n 's/^CMAKE_CACHEFILE_DIR:INTERNAL=//p' "$cache")
  # Physical paths on both sides (a symlinked checkout is not a copy); a
  # directory that no longer exists resolves to "" and so differs.
  here_source=$(_cmake_cache_physical "$source")
  here_build=$(_cmake_cache_physical "$build")
  home=$(_cmake_cache_physical "$home")
  cachedir=$(_cmake_cache_physical "$cachedir")
  if [[ $home != "$here_source" || $cachedir != "$here_build" ]]; then
    echo "scripts/setup: $cache was made for another tree (source '${home:-gone}'," \
         "build '${cachedir:-gone}'); removing it and CMakeFiles/ to configure afresh" >&2
    rm -rf -- "$cache" "$build/CMakeFiles"
  fi
}
