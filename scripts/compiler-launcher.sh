# Sourced by the build scripts: when Debian's ccache is installed, compile through it, with paths
# taken relative to the checkout so that a fresh clone in another folder reuses the cache.
# Sets the array LAUNCHER (cmake arguments; empty without ccache).
LAUNCHER=()
if command -v ccache > /dev/null; then
  export CCACHE_BASEDIR="$PWD"
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
