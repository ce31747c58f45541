"""Native code: everything that turns CasADi functions into machine code and runs it.

* :mod:`.cache` — the on-disk cache (location, keys, locks, atomic entries, integrity);
* :mod:`.progress` — what a long build says while it runs;
* :mod:`.shared_library` — CasADi's generated C and our own C sources → shared libraries;
* :mod:`.simd` — SX instruction lists as four-lane AVX2 C (``jit=True`` on x86-64);
* :mod:`.batch` — evaluation at many frames: mapped CasADi functions, compiled batches;
* :mod:`.geometry_batch` — a model's muscle geometry as compiled batches, found again by
  the model's geometry alone (no expression built when the cache has it);
* :mod:`.staged_geometry` — lengths and Jacobians behind branches for scalar compiled code.
"""

from .cache import CACHE, CacheWarning, cache_dir, compiler
from .shared_library import (
    INLINE_MIN_MAX,
    REQUIRE_JIT,
    c_library,
    generated_source,
    jit_fallback,
    native,
    native_library,
    native_or_warn,
)

__all__ = ["CACHE", "INLINE_MIN_MAX", "REQUIRE_JIT", "CacheWarning", "c_library", "cache_dir",
           "compiler", "generated_source", "jit_fallback", "native", "native_library",
           "native_or_warn"]
