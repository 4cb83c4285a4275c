# Cross build for aarch64 Linux (the Go1's Jetson boards, any arm64 computer on the robot) on a
# Debian 12 x86_64 host, with Debian's cross compiler and multiarch :arm64 libraries. What it needs
# is installed by tools/cross-arm64.sh, which also runs the build (docs/development.md, "The arm64
# cross build"):
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake \
#         -DQUADCTL_PYTHON_MODULE=OFF -DQUADCTL_BENCHMARKS=OFF
#
# Where things come from:
#   compilers     aarch64-linux-gnu-g++ (crossbuild-essential-arm64); ccache works as for x86
#                 (CMakeLists.txt: the compiler is part of ccache's hash)
#   libraries     /usr/lib/aarch64-linux-gnu (the :arm64 packages, multiarch), found through
#                 CMAKE_LIBRARY_ARCHITECTURE; and, for the two dev packages Debian does not make
#                 co-installable with their amd64 twins (liblcm-dev, libyaml-cpp-dev: not
#                 Multi-Arch: same, so installing the :arm64 one would remove the x86 one the host
#                 build needs), their files unpacked into build-arm64-deps/root (or
#                 $QUADCTL_ARM64_DEPS), a second find root; the executables find those libraries
#                 through their build RPATH
#   programs      the host's: lcm-gen (liblcm-bin, x86) generates the LCM types, as for x86
#   tests         ctest runs every test through CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64-static),
#                 whose dynamic loader reads the :arm64 libraries from the multiarch paths
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

if(DEFINED ENV{QUADCTL_ARM64_DEPS})
  set(QUADCTL_ARM64_DEPS_ROOT "$ENV{QUADCTL_ARM64_DEPS}/root")
else()
  get_filename_component(QUADCTL_ARM64_DEPS_ROOT "${CMAKE_CURRENT_LIST_DIR}/../build-arm64-deps/root" ABSOLUTE)
endif()
# The unpacked packages first, then the host's root (its /usr/lib/aarch64-linux-gnu); the x86
# libraries in /usr/lib/x86_64-linux-gnu are never searched (CMAKE_LIBRARY_ARCHITECTURE).
set(CMAKE_FIND_ROOT_PATH "${QUADCTL_ARM64_DEPS_ROOT}" /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)  # host tools: lcm-gen, ccache, pkg-config
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config sees the arm64 .pc files only (not the host's x86 ones). LCM's lcm.pc is not among
# them (it is in the unpacked root, and requires glib-2.0.pc): cmake/lcm_types.cmake then finds the
# library and header directly, as it does on a host without libglib2.0-dev.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

find_program(QUADCTL_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(QUADCTL_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${QUADCTL_QEMU_AARCH64}")
endif()
