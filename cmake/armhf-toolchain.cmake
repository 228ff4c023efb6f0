# Cross build for the board: Debian armhf (ARMv7-A, VFPv3-D16 baseline; the Cortex-A8's
# NEON is used only by the matcher's kernels, chosen at run time). Builds against a Debian
# 12 armhf tree (scripts/armhf makes it) and runs what it built under qemu-arm as a
# Cortex-A8, so CTest and gtest_discover_tests run on the emulated board.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
# GCC's note that passing some structs changed ABI in GCC 7.1: everything here is built by
# one compiler, so it only buries real warnings.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")

set(STEPGUARD_ARMHF_SYSROOT "${CMAKE_CURRENT_LIST_DIR}/../build/armhf-sysroot"
    CACHE PATH "Debian 12 armhf tree with stepguard's -dev packages")
set(CMAKE_SYSROOT "${STEPGUARD_ARMHF_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${STEPGUARD_ARMHF_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config reads the tree's .pc files and prefixes their paths with it.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${STEPGUARD_ARMHF_SYSROOT}/usr/lib/arm-linux-gnueabihf/pkgconfig:${STEPGUARD_ARMHF_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${STEPGUARD_ARMHF_SYSROOT}")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -cpu cortex-a8 -L "${STEPGUARD_ARMHF_SYSROOT}")
