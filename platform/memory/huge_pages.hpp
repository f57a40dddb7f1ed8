// Transparent huge pages for the malloc heap, and when the program started.
//
// Why: the first frame touches some 80 MB of memory for the first time (llvmpipe's render
// targets and binned triangles, the near tiles, the view's tables). At 4 KiB a page that was
// ~20,400 page faults in berann-nav's start-up on Monaco 2016, and a fault is expensive here
// (a virtual machine): with the heap on 2 MiB pages the same start-up takes ~6,800 and its
// first frame comes 100-200 ms sooner (README, "Scale"). glibc puts its heap on
// transparent huge pages with the tunable glibc.malloc.hugetlb=1 (glibc 2.35 on), and reads
// tunables only when a process starts; so the program executes itself again, once, with the
// tunable added to GLIBC_TUNABLES, before it does anything else. glibc does that for the main
// arena only, so on huge pages every thread allocates from it (M_ARENA_MAX 1): the thread that
// reads the pack's index touched 28 MB of feature table on 4 KiB pages (the 10x city: 16,000
// faults to the first frame; 4,100 with one arena).
//
// Defined behaviour: no re-exec (the program goes on as it is) where the kernel offers no
// THP (/sys/kernel/mm/transparent_hugepage/enabled missing or "never"), GLIBC_TUNABLES names
// glibc.malloc.hugetlb already (the user's choice, =0 included), BERANN_HEAP_HUGE_PAGES=0,
// the C library is not glibc, or the exec fails. The heap's pages are then 4 KiB.
// program_start_time() is the first start's, carried across the exec in BERANN_START_NS.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace berann {

/// Called first thing in main() with main()'s argv: returns where it does not re-execute.
void use_huge_pages_for_the_heap(char** argv);

/// Whether this process's heap was asked for huge pages (the tunable is set).
bool heap_on_huge_pages();

/// When main() first ran: before a re-exec (BERANN_START_NS, steady clock), else this
/// process's first call.
std::chrono::steady_clock::time_point program_start_time();

/// GLIBC_TUNABLES with glibc.malloc.hugetlb=1 added, from its value now (`current`: null when
/// unset); none where it names glibc.malloc.hugetlb already.
std::optional<std::string> tunables_with_huge_pages(const char* current);

}  // namespace berann
