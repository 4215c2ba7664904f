// Camera-model files (palace/camera/model_io.hpp): the input as JPL text (CAHV, CAHVOR) and as
// palace's YAML (CAHV, CAHVOR, Tsai). A model that parses is taken as ReadCameraModel and
// ReadCahvorModel take it (validated, then as CAHVOR) and written back in both forms.
#include "fuzz_support.hpp"
#include "palace/camera/model_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::camera;
  const std::string text = palace::fuzz::AsText(data, size);
  for (const palace::Expected<CameraModel>& parsed :
       {ParseJplText(text, "fuzz.cahvor"), ParseYaml(text, "fuzz.yaml")}) {
    if (!parsed) continue;
    (void)ModelTypeName(*parsed);
    (void)ModelSize(*parsed);
    (void)ToYaml(*parsed);
    (void)ToJplText(*parsed);
    if (!ValidateModel(*parsed)) continue;
    (void)AsCahvor(*parsed);
  }
  return 0;
}
