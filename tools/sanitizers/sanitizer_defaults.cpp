// The sanitizers' defaults, compiled into every executable of a -DBERANN_SANITIZE=ON build
// (CMakeLists.txt adds this file to each executable through berann_options), so that ctest,
// CI and a tool run by hand behave alike. ASAN_OPTIONS, UBSAN_OPTIONS and LSAN_OPTIONS in the
// environment still override them. The leak suppressions (Mesa's llvmpipe and its LLVM, not
// our code) are tools/sanitizers/lsan.supp; the build passes its path.
// Not a test hook: nothing here changes what the program does, only how a finding is reported.

extern "C" {

// The sanitizer runtimes look these up by name (weak hooks).
// NOLINTBEGIN(bugprone-reserved-identifier)
const char* __asan_default_options() {
  return "detect_leaks=1:check_initialization_order=1:strict_init_order=1:"
         "detect_stack_use_after_return=1";
}

const char* __ubsan_default_options() {
  return "print_stacktrace=1:halt_on_error=1";
}

const char* __lsan_default_options() {
  return "suppressions=" BERANN_LSAN_SUPPRESSIONS ":print_suppressions=0";
}
// NOLINTEND(bugprone-reserved-identifier)
}
