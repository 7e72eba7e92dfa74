// Default options of the sanitizers for the test binaries (the runtimes call these hooks at
// start-up; environment variables such as TSAN_OPTIONS still override them).
// ThreadSanitizer suppressions: keep them narrow, each with its reason.

extern "C" {

const char* __asan_default_options() { return "detect_leaks=1:detect_stack_use_after_return=1"; }

const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

const char* __tsan_default_options() { return "halt_on_error=1:second_deadlock_stack=1"; }

const char* __tsan_default_suppressions() {
  // Embree builds its BVH on TBB worker threads and hands data between them and our threads
  // through TBB's own atomics, which TSan cannot see (both come from Debian uninstrumented):
  //  - called_from_lib: malloc/free and friends called from inside the two libraries (a free()
  //    on our thread "racing" with the posix_memalign() of a TBB thread);
  //  - race:<module>: reports with a frame of the library in a stack, e.g. Embree's device
  //    set-up writing a std::string on our thread that a TBB thread then compares. Our own
  //    code is still checked wherever Embree is not on the stack, and the callbacks Embree runs
  //    (sphere bounds/intersection) only read the immutable scene.
  return "called_from_lib:libembree3.so\n"
         "called_from_lib:libtbb.so.12\n"
         "race:libembree3.so\n"
         "race:libtbb.so.12\n";
}

}  // extern "C"
