# The compile flags of partrans's own targets, as interface targets that they link: no
# directory-wide flags, and nothing here reaches the installed package (each is linked
# through $<BUILD_INTERFACE:...> by the exported targets, and is itself in no export set).
#
# partrans_build_flags: every library, executable, test and benchmark of the build links it.
# The kernel loops run 2 to 3 times faster with the build machine's full vector width (AVX2,
# AVX-512) than with the x86-64 baseline (SSE2). Values do not change: -ffp-contract=off keeps
# a * b + c two roundings (g++ would otherwise fuse it where FMA exists, so that the same
# formula gives other bits in another loop), the fused multiply-adds the code asks for
# (std::fma, lanes::fma) are rounded once on every processor (in software where it has no
# FMA instruction), and nothing is reassociated. PARTRANS_NATIVE=OFF: a binary that must run
# on other processors.
add_library(partrans_build_flags INTERFACE)
target_compile_options(partrans_build_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
if(PARTRANS_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native PARTRANS_HAS_MARCH_NATIVE)
  if(PARTRANS_HAS_MARCH_NATIVE)
    target_compile_options(partrans_build_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-march=native>)
  endif()
endif()

# partrans_core_flags: what compiling the core's templates wants; in the build tree the core
# brings it to every target that uses the core (a consumer of the installed core gets none).
# Neither errno nor floating-point exception flags are read anywhere: without them, sqrt is an
# instruction and a selection between computed values is a blend, which lets the compiler
# vectorise the kernel loops. Neither option changes a computed value.
add_library(partrans_core_flags INTERFACE)
target_compile_options(partrans_core_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno -fno-trapping-math>)
# Built without AVX-512, GCC notes that the 64-byte vectors of lanes.hpp, passed by value,
# have no register convention; they only pass between inline functions of one program.
target_compile_options(partrans_core_flags INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
