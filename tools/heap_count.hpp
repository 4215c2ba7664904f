// Counting the heap allocations of a stretch of code, for the flight loop's "no allocation
// after start-up" (a test and the SLAD bench use it). Linking palace_heap_count replaces the
// program's global operator new with one that counts, from any thread, while counting is on;
// the array and aligned forms reach it or malloc, and every form frees with free.
#pragma once

namespace palace::tools {

void StartCountingAllocations();  // resets the count
long StopCountingAllocations();   // the operator new calls since the start

}  // namespace palace::tools
