#include "common/heap_pages.h"

#if __has_include(<malloc.h>)
#include <malloc.h>
#endif

// A sanitizer brings its own allocator: glibc's heap is then never set up, and malloc_trim walks
// arenas that do not exist (AddressSanitizer: a read at address 8 from a thread rank's list build).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PEBBLEDEM_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define PEBBLEDEM_SANITIZER_ALLOCATOR 1
#endif
#endif

namespace pebbledem {

void give_back_free_heap_pages() {
#if defined(__GLIBC__) && !defined(PEBBLEDEM_SANITIZER_ALLOCATOR)
  malloc_trim(0);
#endif
}

}  // namespace pebbledem
