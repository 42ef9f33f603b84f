#include "aviary/cli/command.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // glibc hands freed blocks of more than its mmap threshold (at most 32 MB) and heap tops of
  // more than 128 kB back to the kernel. The segmenter's activations (libtorch), OpenCV's
  // temporaries and the decoded frames are allocated and freed every frame, so their pages
  // were faulted in again every time: 17% of the CPU samples of the demo's `aviary run`
  // (perf), which took 0.6-0.8 of the wall time with the blocks kept (docs/pipeline.md,
  // "Streaming and memory"). The memory kept is about the most any frame needed.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  return aviary::cli::Main(argc, argv);
}
