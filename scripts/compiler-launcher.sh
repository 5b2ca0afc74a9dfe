# Sourced by the build scripts: when Debian's ccache is installed, compile through it, with paths
# taken relative to the checkout so that a fresh clone in another folder reuses the cache.
# Sets the array LAUNCHER (cmake arguments; empty without ccache).
LAUNCHER=()
if command -v ccache > /dev/null; then
  export CCACHE_BASEDIR="$PWD"
  # The sanitizer and fuzz builds compile with -g1; with debug info ccache also hashes the working
  # directory (hash_dir), so a clone in another folder would miss the cache for those two builds.
  # The price: their debug info names the folder of the clone that filled the cache.
  export CCACHE_NOHASHDIR=1
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
