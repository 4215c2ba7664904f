// What becomes of the template after a match (thesis §2.2 step 5 and ch. 6's future work).
#pragma once

namespace palace::track {

enum class TemplatePolicy {
  // Thesis §2.2 step 5: each matched region (at the integer peak) replaces the template. Every
  // frame's rounding and matching error is kept: the feature random-walks (≈ 10 px in a 2-min
  // hover, Fig. 4.24).
  kReplace,
  // Ch. 6: the first frame's template is kept (warped by the predicted scale and rotation). No
  // drift while it still matches; lost once the view has changed too much.
  kFirst,
  // The reference template is kept, warped by the prediction, while its coherence stays at or
  // above refresh_coherence and the predicted scale since it was taken stays within
  // refresh_scale_ratio; otherwise it is re-taken from the current frame at the sub-pixel
  // match (the fraction kept, not rounded). Drift accrues only at the rare refreshes.
  kHybrid,
};

const char* ToString(TemplatePolicy policy);

}  // namespace palace::track
