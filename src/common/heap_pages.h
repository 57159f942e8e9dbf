#pragma once
// The heap's free pages given back to the system. glibc keeps the pages of freed blocks under its
// mmap threshold (1 MiB in pebbledem: src/cli/main.cpp) resident for reuse, wherever in the heap
// they lie; only the top of the heap is trimmed on its own. A list build frees many such blocks
// (its search's and gather table's scratch), and what the next allocations leave of them is
// resident and unused for hundreds of steps: 1-2 MiB of a 40,000-pebble run's peak
// (docs/performance.md, "A run's memory, session 29").
namespace pebbledem {

// glibc's malloc_trim(0) (every arena, free pages anywhere in the heap); nothing elsewhere, nor
// under a sanitizer, whose allocator is its own.
// Results cannot depend on it: it moves no live block.
void give_back_free_heap_pages();

// Gives them back when the scope ends. Declared first in a function, its destructor runs after
// every other local's: after the function's scratch is freed.
struct GiveBackFreeHeapPagesAtExit {
  GiveBackFreeHeapPagesAtExit() = default;
  GiveBackFreeHeapPagesAtExit(const GiveBackFreeHeapPagesAtExit&) = delete;
  GiveBackFreeHeapPagesAtExit& operator=(const GiveBackFreeHeapPagesAtExit&) = delete;
  ~GiveBackFreeHeapPagesAtExit() { give_back_free_heap_pages(); }
};

}  // namespace pebbledem
