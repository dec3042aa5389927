// Private to the renderer: the memory figure checkRenderMemory() (render.h) is given.
#pragma once

namespace geri::detail {

// The memory the system can give now (MemAvailable), or the physical memory where that is unknown.
double availableMemory();

}  // namespace geri::detail
