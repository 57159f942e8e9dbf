#include "common/heap_pages.h"

#if __has_include(<malloc.h>)
#include <malloc.h>
#endif

namespace pebbledem {

void give_back_free_heap_pages() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace pebbledem
