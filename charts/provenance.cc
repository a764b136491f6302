#include "charts/provenance.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "base/text.h"

namespace gradeflow::charts {

namespace {

using Json = nlohmann::ordered_json;

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string Num(double v) { return FormatSignificant(v, 10); }

void Text(std::string* out, const char* name, const std::string& value) {
  if (value.empty()) return;
  *out += std::string("<") + name + ">" + Escape(value) + "</" + name + ">";
}

void Number(std::string* out, const char* name, const std::optional<double>& value) {
  if (value) *out += std::string("<") + name + ">" + Num(*value) + "</" + name + ">";
}

/// The text of a child element without children of its own, or "".
std::string ChildText(const tinyxml2::XMLElement* root, const char* name) {
  const auto* e = root->FirstChildElement(name);
  if (!e || e->FirstChildElement()) return {};
  const char* t = e->GetText();
  return t ? std::string(t) : std::string();
}

std::optional<double> ChildNumber(const tinyxml2::XMLElement* root, const char* name) {
  double v = 0;
  const std::string t = ChildText(root, name);
  if (t.empty() || !ParseNumber(t, &v)) return std::nullopt;
  return v;
}

Json ElementToJson(const tinyxml2::XMLElement* e) {
  const bool has_children = e->FirstChildElement() != nullptr;
  const bool has_attrs = e->FirstAttribute() != nullptr;
  const char* text = e->GetText();
  if (!has_children && !has_attrs) return text ? Json(std::string(text)) : Json(nullptr);
  Json j = Json::object();
  for (const auto* a = e->FirstAttribute(); a; a = a->Next()) j[a->Name()] = a->Value();
  if (text && !has_children) j["text"] = text;
  std::vector<std::string> lists;  // names that occur more than once: arrays
  for (const auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    Json v = ElementToJson(c);
    const std::string name = c->Name();
    if (!j.contains(name)) {
      j[name] = std::move(v);
    } else if (std::find(lists.begin(), lists.end(), name) != lists.end()) {
      j[name].push_back(std::move(v));
    } else {
      Json arr = Json::array();
      arr.push_back(std::move(j[name]));
      arr.push_back(std::move(v));
      j[name] = std::move(arr);
      lists.push_back(name);
    }
  }
  return j;
}

bool ParseMetadata(const std::string& xml, tinyxml2::XMLDocument* doc) {
  const std::string wrapped = "<metadata>" + xml + "</metadata>";
  return doc->Parse(wrapped.c_str(), wrapped.size()) == tinyxml2::XML_SUCCESS && doc->RootElement();
}

}  // namespace

std::string ProvenanceXml(const Provenance& p) {
  std::string md;
  if (!p.from_grade.empty() || !p.to_grade.empty())
    md += "<grades from=\"" + Escape(p.from_grade) + "\" to=\"" + Escape(p.to_grade) + "\"/>";
  Text(&md, "generator", p.generator);
  Text(&md, "problem_hash", p.problem_hash);
  Text(&md, "status", p.status);
  Number(&md, "cost", p.cost);
  Number(&md, "max_terminal_residual", p.max_terminal_residual);
  Number(&md, "horizon", p.horizon);
  Text(&md, "plant", p.plant);
  Text(&md, "plant_config", p.plant_config);
  Text(&md, "dcs", p.dcs);
  Text(&md, "parameterization", p.parameterization);
  Text(&md, "made", p.made);
  if (!p.problem_json.empty()) md += "<problem format=\"json\">" + Escape(p.problem_json) + "</problem>";
  return md;
}

Provenance ReadProvenance(const std::string& xml) {
  Provenance p;
  tinyxml2::XMLDocument doc;
  if (xml.empty() || !ParseMetadata(xml, &doc)) return p;
  const auto* root = doc.RootElement();
  if (const auto* g = root->FirstChildElement("grades")) {
    if (const char* f = g->Attribute("from")) p.from_grade = f;
    if (const char* t = g->Attribute("to")) p.to_grade = t;
  }
  p.generator = ChildText(root, "generator");
  p.problem_hash = ChildText(root, "problem_hash");
  p.status = ChildText(root, "status");
  p.cost = ChildNumber(root, "cost");
  p.max_terminal_residual = ChildNumber(root, "max_terminal_residual");
  p.horizon = ChildNumber(root, "horizon");
  p.plant = ChildText(root, "plant");
  p.plant_config = ChildText(root, "plant_config");
  p.dcs = ChildText(root, "dcs");
  p.parameterization = ChildText(root, "parameterization");
  p.made = ChildText(root, "made");
  if (const auto* pr = root->FirstChildElement("problem");
      pr && pr->Attribute("format", "json") && pr->GetText())
    p.problem_json = pr->GetText();
  return p;
}

Json MetadataToJson(const std::string& xml) {
  if (xml.empty()) return Json::object();
  tinyxml2::XMLDocument doc;
  if (!ParseMetadata(xml, &doc)) return Json{{"text", xml}};
  Json j = ElementToJson(doc.RootElement());
  if (!j.is_object()) return Json{{"text", xml}};
  return j;
}

}  // namespace gradeflow::charts
