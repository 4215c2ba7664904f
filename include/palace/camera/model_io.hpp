// Reading and writing camera-model files.
//
// Two forms:
//  - JPL text (".cahv", ".cahvor", ".cmod"), as JPL's cmod and mrcal write it:
//      Dimensions = W H
//      C = x y z   A = …   H = …   V = …   [O = …   R = r0 r1 r2]
//    one vector per line. Every other line ("Hs = …", "Model = …", "Theta = …", free
//    comments) is tolerated and ignored. CAHVORE ("E = …") is recognised and refused.
//  - YAML (".yaml", ".yml"): palace's own form, for CAHV, CAHVOR and Tsai models, with
//    strict keys (an unknown key is an error, naming it).
#pragma once

#include <string>
#include <variant>

#include "palace/camera/cahv_model.hpp"
#include "palace/camera/cahvor_model.hpp"
#include "palace/camera/tsai_model.hpp"
#include "palace/core/expected.hpp"

namespace palace::camera {

using CameraModel = std::variant<TsaiModel, CahvModel, CahvorModel>;

// "TSAI", "CAHV" or "CAHVOR".
const char* ModelTypeName(const CameraModel& model);
ImageSize ModelSize(const CameraModel& model);
Status ValidateModel(const CameraModel& model);

enum class ModelFileFormat { kJplText, kYaml };

// The format a path's extension names; kInvalidArgument for any other extension.
Expected<ModelFileFormat> ModelFileFormatFromPath(const std::string& path);

// Parses JPL text; source_name is used in messages ("left.cahvor: line 3: ...").
Expected<CameraModel> ParseJplText(const std::string& text, const std::string& source_name);
// JPL text of a CAHV or CAHVOR model; kUnsupported for a Tsai model (convert it first).
Expected<std::string> ToJplText(const CameraModel& model);

Expected<CameraModel> ParseYaml(const std::string& text, const std::string& source_name);
std::string ToYaml(const CameraModel& model);

// Reads a model file of either form, chosen by extension (by content for any other
// extension), and validates it.
Expected<CameraModel> ReadCameraModel(const std::string& path);
// Writes a model in the form its path's extension names.
Status WriteCameraModel(const CameraModel& model, const std::string& path);

// Any model as CAHVOR: CAHV gains O = A, R = 0; Tsai is converted (TsaiToCahvor).
Expected<CahvorModel> AsCahvor(const CameraModel& model);
// Reads any model file and returns it as CAHVOR.
Expected<CahvorModel> ReadCahvorModel(const std::string& path);

}  // namespace palace::camera
