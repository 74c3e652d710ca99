// The texture path's blur kernel (the talk's appendix): a 13-tap Poisson disc.
#pragma once

namespace wr::gl::detail {

// The 13 taps as (x, y) pairs in the unit disc: the centre, then 12 points by best-candidate
// (Mitchell) sampling with a fixed generator, so every run and every machine blurs alike.
void poisson_taps(float taps[26]);

}  // namespace wr::gl::detail
