// libFuzzer harness for the documents a user or a station hands to the host (preset asan): the
// scene (cib-scene/1, `cib render`), the session metadata (cib-session/1, `cib measure`) and the
// station configuration (TOML, `cib run`). Each input is parsed and validated exactly as the
// commands do; a refusal must be the document's own error type naming a field, anything else
// (another exception, a crash, a sanitizer report, a hang) is a finding. A scene that is accepted is
// also checked against the render budget.
//
// Structure-aware: the custom mutator parses a JSON input and changes one value of it the way a
// hostile but fair user would (a number to 0, -1, 1e308, 1e-308, a huge integer or a fraction; a
// value to another type; a key removed; an array element repeated), then writes it back; other
// inputs (TOML, broken JSON) get libFuzzer's byte mutations. Corpus: the repo's scenes
// (tools/scenes), the station.toml of docs/station.md and tests/fuzz/seeds.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "common/json_fields.h"
#include "measure/session_meta.h"
#include "render/scene_io.h"
#include "render/session_writer.h"
#include "station/station_config.h"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace {

using nlohmann::json;

void CheckScene(const json& doc) {
  try {
    std::vector<std::string> warnings;
    const cib::render::Scene scene = cib::render::SceneFromJson(doc, &warnings);
    cib::render::CheckSessionOptions(scene, {});
  } catch (const cib::render::SceneError&) {
  }
}

void CheckSession(const json& doc) {
  try {
    cib::measure::SessionMetaFromJson(doc);
  } catch (const cib::measure::MeasureError&) {
  }
}

// Every node of a document, for the mutator to pick one.
void Collect(json& j, std::vector<json*>* nodes) {
  nodes->push_back(&j);
  if (j.is_structured())
    for (auto& child : j) Collect(child, nodes);
}

void MutateValue(json* node, std::mt19937& rng) {
  static const std::vector<json> kValues = {0, -1, 1, 1e308, -1e308, 1e-308, 4294967296.0, 1e18, 0.5, -0.5,
                                            "", "x", nullptr, true, json::array(), json::object(), json::array({1, 2})};
  std::uniform_int_distribution<int> what(0, 4);
  switch (what(rng)) {
    case 0:  // a number scaled or its sign changed
      if (node->is_number()) {
        *node = node->get<double>() * (std::uniform_int_distribution<int>(0, 1)(rng) ? -1.0 : 1000.0);
        return;
      }
      [[fallthrough]];
    case 1:
    case 2:
      *node = kValues[std::uniform_int_distribution<size_t>(0, kValues.size() - 1)(rng)];
      return;
    case 3:  // a key removed
      if (node->is_object() && !node->empty()) {
        auto it = node->begin();
        std::advance(it, std::uniform_int_distribution<size_t>(0, node->size() - 1)(rng));
        node->erase(it);
        return;
      }
      [[fallthrough]];
    default:  // an array element repeated
      if (node->is_array() && !node->empty()) {
        node->push_back((*node)[std::uniform_int_distribution<size_t>(0, node->size() - 1)(rng)]);
        return;
      }
      *node = kValues[std::uniform_int_distribution<size_t>(0, kValues.size() - 1)(rng)];
  }
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  std::mt19937 rng(seed);
  json doc = json::parse(std::string(reinterpret_cast<const char*>(data), size), nullptr, false);
  if (doc.is_discarded() || !doc.is_structured() || std::uniform_int_distribution<int>(0, 9)(rng) == 0)
    return LLVMFuzzerMutate(data, size, max_size);
  std::vector<json*> nodes;
  Collect(doc, &nodes);
  MutateValue(nodes[std::uniform_int_distribution<size_t>(0, nodes.size() - 1)(rng)], rng);
  const std::string out = doc.dump();
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  json doc;
  try {
    doc = cib::json_fields::ParseText(text);
  } catch (const cib::json_fields::TextError&) {
    // Not JSON: the station configuration's TOML.
    try {
      cib::station::ParseStationConfig(text, "station.toml");
    } catch (const cib::station::ConfigError&) {
    }
    return 0;
  }
  const std::string format = doc.is_object() && doc.contains("format") && doc["format"].is_string()
                                 ? doc["format"].get<std::string>()
                                 : "";
  if (format != "cib-session/1") CheckScene(doc);
  if (format != "cib-scene/1") CheckSession(doc);
  return 0;
}
