// CityGML reader: libcitygml's object tree -> SourceBuildings -> assemble_building().
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include <expat.h>
#include <glm/common.hpp>

#include <citygml/citygml.h>
#include <citygml/citygmllogger.h>
#include <citygml/citymodel.h>
#include <citygml/cityobject.h>
#include <citygml/geometry.h>
#include <citygml/linearring.h>
#include <citygml/polygon.h>

#include "bake/citymodel/building_assembly.hpp"
#include "bake/citymodel/city_model_common.hpp"

namespace berann::bake {
namespace {

using CityObjectType = citygml::CityObject::CityObjectsType;

// Keeps libcitygml's errors for the Result message, counts its warnings. libcitygml's logger
// base has a non-virtual destructor; it is only ever held as shared_ptr<CapturingLogger>'s
// control block, which destroys the derived type.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class CapturingLogger final : public citygml::CityGMLLogger {
 public:
  CapturingLogger() : CityGMLLogger(LOGLEVEL::LL_WARNING) {}
  void log(LOGLEVEL level, const std::string& message, const char* /*file*/,
           int /*line*/) const override {
    if (level == LOGLEVEL::LL_ERROR) {
      if (errors_.size() < 3) errors_.push_back(message);
    } else if (warnings_++ == 0) {
      first_warning_ = message;
    }
  }
  std::string errors() const {
    std::string out;
    for (const std::string& e : errors_) out += (out.empty() ? "" : "; ") + e;
    return out.empty() ? "libcitygml found no city model in it" : out;
  }
  std::size_t warnings() const { return warnings_; }
  const std::string& first_warning() const { return first_warning_; }

 private:
  mutable std::vector<std::string> errors_;
  mutable std::size_t warnings_ = 0;
  mutable std::string first_warning_;
};
#pragma GCC diagnostic pop

// What expat sees of a CityGML file: the model's own gml:Envelope (CityModel/boundedBy,
// before the first cityObjectMember; an object's boundedBy is that object's box, not the
// file's) and the first srsName anywhere, the CRS fallback when the model names none.
struct DeclaredEnvelope {
  std::string model_srs;  // CityModel/boundedBy/Envelope/@srsName
  std::string first_srs;  // the first srsName of any element
  bool has_corners = false;
  glm::dvec3 lower{0.0}, upper{0.0};
};

// "85000 447500 0" (2 or 3 finite numbers) -> a point; nullopt otherwise.
std::optional<glm::dvec3> corner_point(const std::string& text) {
  std::istringstream in(text);
  glm::dvec3 p(0.0);
  int n = 0;
  double v = 0.0;
  while (in >> v) {
    if (n == 3 || !std::isfinite(v)) return std::nullopt;
    p[n++] = v;
  }
  if (!in.eof() || n < 2) return std::nullopt;
  return p;
}

class EnvelopeScanner {
 public:
  // With `parser`, parsing stops at the first cityObjectMember once the model's envelope and
  // an srsName are known (the extent needs no more of the file).
  explicit EnvelopeScanner(XML_Parser stop_early = nullptr) : stop_early_(stop_early) {}

  static void declaration(void* data, const XML_Char* version, const XML_Char*, int) {
    if (version != nullptr) static_cast<EnvelopeScanner*>(data)->xml_version_ = version;
  }
  // The XML declaration's version ("" without one); XML 1.x is "1." and digits.
  bool xml_version_ok() const {
    const std::string& v = xml_version_;
    return v.empty() || (v.size() > 2 && v.compare(0, 2, "1.") == 0 &&
                         v.find_first_not_of("0123456789", 2) == std::string::npos);
  }
  const std::string& xml_version() const { return xml_version_; }

  static void start(void* data, const XML_Char* name, const XML_Char** attributes) {
    auto* self = static_cast<EnvelopeScanner*>(data);
    const std::string local = local_name(name);
    const int depth = ++self->depth_;
    if (self->root_.empty()) {
      self->root_ = local;
      const std::string n = name;
      const std::size_t space = n.find_last_of(' ');
      self->root_namespace_ = space == std::string::npos ? "" : n.substr(0, space);
    }
    std::string srs;
    for (const XML_Char** a = attributes; a[0] != nullptr; a += 2)
      if (local_name(a[0]) == "srsName") srs = a[1];
    if (!srs.empty() && self->env_.first_srs.empty()) self->env_.first_srs = srs;
    if (depth == 2 && local == "cityObjectMember") {
      self->past_header_ = true;
      if (self->stop_early_ != nullptr && self->envelope().has_corners &&
          !self->env_.first_srs.empty()) {
        self->stopped_ = true;
        XML_StopParser(self->stop_early_, XML_FALSE);
      }
    }
    if (self->past_header_) return;
    self->path_.resize(static_cast<std::size_t>(depth - 1));
    self->path_.push_back(local);
    if (depth == 3 && self->in_model_envelope()) self->env_.model_srs = srs;
    if (depth == 4 && self->in_model_envelope()) self->text_.clear();
  }

  static void end(void* data, const XML_Char* name) {
    auto* self = static_cast<EnvelopeScanner*>(data);
    if (!self->past_header_ && self->depth_ == 4 && self->in_model_envelope()) {
      const std::string local = local_name(name);
      if (local == "lowerCorner" || local == "upperCorner" || local == "pos")
        self->corners_.push_back(corner_point(self->text_));
    }
    --self->depth_;
  }

  static void text(void* data, const XML_Char* s, int length) {
    auto* self = static_cast<EnvelopeScanner*>(data);
    if (!self->past_header_ && self->depth_ == 4 && self->in_model_envelope())
      self->text_.append(s, static_cast<std::size_t>(length));
  }

  const std::string& root() const { return root_; }
  const std::string& root_namespace() const { return root_namespace_; }
  bool stopped() const { return stopped_; }

  DeclaredEnvelope envelope() const {
    DeclaredEnvelope env = env_;
    if (corners_.size() == 2 && corners_[0] && corners_[1]) {
      env.lower = *corners_[0];
      env.upper = *corners_[1];
      env.has_corners = true;
    }
    return env;
  }

 private:
  // expat's namespace-qualified names are "uri local".
  static std::string local_name(const XML_Char* name) {
    const std::string n = name;
    return n.substr(n.find_last_of(' ') + 1);
  }
  bool in_model_envelope() const {
    return path_.size() >= 3 && path_[0] == "CityModel" && path_[1] == "boundedBy" &&
           path_[2] == "Envelope";
  }

  XML_Parser stop_early_;
  std::string xml_version_;
  bool stopped_ = false;
  int depth_ = 0;
  bool past_header_ = false;
  std::string root_;
  std::string root_namespace_;
  std::vector<std::string> path_;  // element names from the root, in the header only
  std::string text_;
  std::vector<std::optional<glm::dvec3>> corners_;
  DeclaredEnvelope env_;
};

// libcitygml reports malformed XML only by throwing Xerces' exception type, whose headers we do
// not build against; expat checks well-formedness first and says where the file breaks. The
// same pass finds the model's envelope and srsName. With `header_only`, it stops where the
// objects begin when the model declares its envelope (and does not check the rest).
Result<DeclaredEnvelope> scan_citygml(const std::string& path, bool header_only = false) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open " + path};
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> parser(
      XML_ParserCreateNS(nullptr, ' '), &XML_ParserFree);
  EnvelopeScanner scanner(header_only ? parser.get() : nullptr);
  XML_SetUserData(parser.get(), &scanner);
  XML_SetElementHandler(parser.get(), &EnvelopeScanner::start, &EnvelopeScanner::end);
  XML_SetCharacterDataHandler(parser.get(), &EnvelopeScanner::text);
  XML_SetXmlDeclHandler(parser.get(), &EnvelopeScanner::declaration);
  std::vector<char> chunk(1 << 20);
  bool last = false;
  while (!last) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<int>(in.gcount());
    last = n < static_cast<int>(chunk.size());
    const XML_Status status = XML_Parse(parser.get(), chunk.data(), n, last ? 1 : 0);
    if (scanner.stopped()) break;
    if (status == XML_STATUS_ERROR)
      return Error{path + ": not a valid CityGML file: line " +
                   std::to_string(XML_GetCurrentLineNumber(parser.get())) + ", column " +
                   std::to_string(XML_GetCurrentColumnNumber(parser.get())) + ": " +
                   XML_ErrorString(XML_GetErrorCode(parser.get()))};
  }
  // Xerces, under libcitygml, rejects any other version too, but leaks what it had read.
  if (!scanner.xml_version_ok())
    return Error{path + ": not a valid CityGML file: line 1: XML version \"" +
                 scanner.xml_version() + "\", expected 1.0 or 1.1"};
  if (scanner.root() != "CityModel")
    return Error{path + ": not a valid CityGML file: the root element is <" + scanner.root() +
                 ">, expected <CityModel>"};
  // libcitygml reads 1.0 and 2.0; a 3.0 model (its own namespace) would come out empty.
  if (scanner.root_namespace().find("opengis.net/citygml/3.") != std::string::npos)
    return Error{path + ": CityGML 3.0 (" + scanner.root_namespace() +
                 ") is not supported: Berann reads CityGML 1.0 and 2.0 and CityJSON; convert "
                 "the model to CityGML 2.0 or CityJSON first"};
  return scanner.envelope();
}

struct LoadedModel {
  std::shared_ptr<const citygml::CityModel> model;
  std::size_t parser_warnings = 0;
  std::string first_warning;
  DeclaredEnvelope declared;
};

Result<LoadedModel> load_citygml(const std::string& path) {
  Result<DeclaredEnvelope> scanned = scan_citygml(path);
  if (!scanned) return scanned.error();
  citygml::ParserParams params;
  params.tesselate = false;    // we triangulate ourselves, the same way as CityJSON
  params.keepVertices = true;  // keep the rings (outer and holes)
  params.optimize = false;
  auto logger = std::make_shared<CapturingLogger>();
  LoadedModel loaded;
  loaded.declared = *scanned;
  try {
    loaded.model = citygml::load(path, params, logger);
  } catch (const std::exception& e) {
    return Error{path + ": not a valid CityGML file: " + e.what()};
  } catch (...) {  // Xerces' exceptions are not std::exceptions
    return Error{path + ": not a valid CityGML file: " + logger->errors()};
  }
  if (!loaded.model) return Error{path + ": not a valid CityGML file: " + logger->errors()};
  loaded.parser_warnings = logger->warnings();
  loaded.first_warning = logger->first_warning();
  return loaded;
}

// The model's srsName: its envelope's, else libcitygml's, else the file's first srsName (a
// CityGML file's geometries share one CRS; files mixing several are not supported).
std::string model_srs(const LoadedModel& loaded) {
  if (!loaded.declared.model_srs.empty()) return loaded.declared.model_srs;
  if (!loaded.model->getSRSName().empty()) return loaded.model->getSRSName();
  return loaded.declared.first_srs;
}

bool is_boundary_surface(CityObjectType t) {
  switch (t) {
    case CityObjectType::COT_WallSurface:
    case CityObjectType::COT_RoofSurface:
    case CityObjectType::COT_GroundSurface:
    case CityObjectType::COT_ClosureSurface:
    case CityObjectType::COT_OuterCeilingSurface:
    case CityObjectType::COT_OuterFloorSurface:
      return true;
    default:
      return false;
  }
}

SurfaceKind kind_of(citygml::Geometry::GeometryType t) {
  using G = citygml::Geometry::GeometryType;
  switch (t) {
    case G::GT_Ground:
      return SurfaceKind::ground;
    case G::GT_Roof:
      return SurfaceKind::roof;
    case G::GT_Wall:
      return SurfaceKind::wall;
    case G::GT_Unknown:
      return SurfaceKind::unknown;
    default:
      return SurfaceKind::other;
  }
}

template <typename Fn>
void for_each_polygon(const citygml::Geometry& g, SurfaceKind kind, const Fn& fn) {
  const SurfaceKind own = kind_of(g.getType());
  const SurfaceKind k = own != SurfaceKind::unknown ? own : kind;
  for (unsigned i = 0; i < g.getPolygonsCount(); ++i) fn(*g.getPolygon(i), k, g.getLOD());
  for (unsigned i = 0; i < g.getGeometriesCount(); ++i) for_each_polygon(g.getGeometry(i), k, fn);
}

// Calls fn(polygon, kind, lod) for the polygons of `object` and its boundary surfaces (not
// its BuildingParts, which are parts of their own).
template <typename Fn>
void for_each_own_polygon(const citygml::CityObject& object, SurfaceKind kind, const Fn& fn) {
  for (unsigned i = 0; i < object.getGeometriesCount(); ++i)
    for_each_polygon(object.getGeometry(i), kind, fn);
  for (unsigned i = 0; i < object.getChildCityObjectsCount(); ++i) {
    const citygml::CityObject& child = object.getChildCityObject(i);
    if (is_boundary_surface(child.getType()))
      for_each_own_polygon(child, surface_kind_from_name(child.getTypeAsString()), fn);
  }
}

class BuildingReader {
 public:
  BuildingReader(const std::string& path, const Reprojector& reprojector, ImportReport& report)
      : path_(path), reprojector_(reprojector), report_(report) {}

  SourceBuilding read(const citygml::CityObject& building) {
    SourceBuilding source;
    source.source_id = "citygml:" + building.getId();
    for (const auto& [key, value] : building.getAttributes()) source.tags[key] = value.asString();
    if (auto it = source.tags.find("name"); it != source.tags.end()) source.name = it->second;
    std::vector<const citygml::CityObject*> objects;
    collect_parts(building, objects);
    seen_.clear();
    for (const citygml::CityObject* o : objects) {
      SourcePart part = read_part(*o);
      if (!part.faces.empty()) source.parts.push_back(std::move(part));
    }
    return source;
  }

 private:
  void collect_parts(const citygml::CityObject& object,
                     std::vector<const citygml::CityObject*>& out) {
    out.push_back(&object);
    for (unsigned i = 0; i < object.getChildCityObjectsCount(); ++i) {
      const citygml::CityObject& child = object.getChildCityObject(i);
      if (child.getType() == CityObjectType::COT_BuildingPart) {
        report_.count("building_part");
        collect_parts(child, out);
      } else if (!is_boundary_surface(child.getType())) {
        report_.count(skipped_key(child.getTypeAsString()));
      }
    }
  }

  // The faces of the highest LoD `object` has (as for CityJSON: per object, so a part's LoD2
  // does not hide its building's LoD1).
  SourcePart read_part(const citygml::CityObject& object) {
    unsigned max_lod = 0;
    for_each_own_polygon(object, SurfaceKind::unknown,
                         [&](const citygml::Polygon&, SurfaceKind, unsigned lod) {
                           max_lod = std::max(max_lod, lod);
                         });
    SourcePart part;
    part.id = object.getId();
    // A polygon may appear twice (a boundary surface and an xlinked lod2Solid member): keep
    // one face, with the most specific kind.
    std::map<const citygml::Polygon*, std::size_t> index;
    for_each_own_polygon(object, SurfaceKind::unknown,
                         [&](const citygml::Polygon& polygon, SurfaceKind kind, unsigned lod) {
                           if (lod != max_lod) return;
                           if (auto it = index.find(&polygon); it != index.end()) {
                             if (it->second != kNoFace && kind != SurfaceKind::unknown)
                               part.faces[it->second].kind = kind;
                             return;
                           }
                           if (!seen_.insert(&polygon).second) return;  // another part's
                           index[&polygon] = add_face(polygon, kind, part.faces);
                         });
    return part;
  }

  static constexpr std::size_t kNoFace = static_cast<std::size_t>(-1);

  bool to_ring(const citygml::LinearRing* ring, Ring3& out) {
    out.clear();
    if (ring == nullptr) return false;
    for (const TVec3d& v : ring->getVertices()) {
      const glm::dvec3 p = reprojector_.to_enu(v.x, v.y, v.z);
      if (!std::isfinite(p.x)) return false;
      out.push_back(p);
    }
    out = clean_ring(out);
    return true;
  }

  std::size_t add_face(const citygml::Polygon& polygon, SurfaceKind kind,
                       std::vector<SourceFace>& faces) {
    SourceFace face;
    face.kind = kind;
    bool ok = to_ring(polygon.exteriorRing().get(), face.face.outer);
    for (const auto& ring : polygon.interiorRings()) {
      Ring3 hole;
      ok = ok && to_ring(ring.get(), hole);
      if (hole.size() >= 3) face.face.holes.push_back(std::move(hole));
    }
    if (!ok) {
      report_.count("rejected:face:bad_vertex");
      report_.warn(path_ + ": polygon " + polygon.getId() +
                   ": a vertex does not transform to WGS84, face dropped");
      return kNoFace;
    }
    faces.push_back(std::move(face));
    return faces.size() - 1;
  }

  const std::string& path_;
  const Reprojector& reprojector_;
  ImportReport& report_;
  std::set<const citygml::Polygon*> seen_;
};

// The box of every polygon's outer ring, of every object (min above max when there is none).
SourceBounds geometry_bounds(const citygml::CityModel& model) {
  SourceBounds b{glm::dvec3(1e300), glm::dvec3(-1e300), {}};
  for (const citygml::CityObject* root : model.getRootCityObjects()) {
    std::vector<const citygml::CityObject*> stack{root};
    while (!stack.empty()) {
      const citygml::CityObject* o = stack.back();
      stack.pop_back();
      for (unsigned i = 0; i < o->getChildCityObjectsCount(); ++i)
        stack.push_back(&o->getChildCityObject(i));
      for (unsigned i = 0; i < o->getGeometriesCount(); ++i)
        for_each_polygon(o->getGeometry(i), SurfaceKind::unknown,
                         [&](const citygml::Polygon& p, SurfaceKind, unsigned) {
                           if (!p.exteriorRing()) return;
                           for (const TVec3d& v : p.exteriorRing()->getVertices()) {
                             b.min = glm::min(b.min, glm::dvec3(v.x, v.y, v.z));
                             b.max = glm::max(b.max, glm::dvec3(v.x, v.y, v.z));
                           }
                         });
    }
  }
  return b;
}

}  // namespace

Result<SourceBounds> citygml_bounds(const std::string& path, const CityModelOptions& options) {
  Result<DeclaredEnvelope> env = scan_citygml(path, /*header_only=*/true);
  if (!env) return env.error();
  if (env->has_corners) {
    Result<std::string> crs =
        resolve_crs(env->model_srs.empty() ? env->first_srs : env->model_srs, path, options);
    if (!crs) return crs.error();
    return SourceBounds{glm::min(env->lower, env->upper), glm::max(env->lower, env->upper), *crs};
  }
  // No model envelope: the box of every polygon (an object's own boundedBy is not the file's).
  Result<LoadedModel> loaded = load_citygml(path);
  if (!loaded) return loaded.error();
  Result<std::string> crs = resolve_crs(model_srs(*loaded), path, options);
  if (!crs) return crs.error();
  SourceBounds b = geometry_bounds(*loaded->model);
  b.crs = *crs;
  if (b.min.x > b.max.x) return Error{path + ": no envelope and no geometry, so no extent"};
  return b;
}

Result<std::vector<Building>> import_citygml(const std::string& path, const LocalFrame& frame,
                                             ImportReport& report,
                                             const CityModelOptions& options) {
  Result<LoadedModel> loaded = load_citygml(path);
  if (!loaded) return loaded.error();
  const citygml::CityModel& model = *loaded->model;
  Result<Reprojector> reprojector =
      make_reprojector(model_srs(*loaded), path, options, frame, geometry_bounds(model), report);
  if (!reprojector) return reprojector.error();
  if (loaded->parser_warnings > 0) {
    report.count("citygml:parser_warning", loaded->parser_warnings);
    report.warn(path + ": libcitygml: " + loaded->first_warning + " (" +
                std::to_string(loaded->parser_warnings) + " parser warnings in all)");
  }

  BuildingReader reader(path, *reprojector, report);
  FaceTriangulator triangulator;
  std::vector<Building> buildings;
  for (const citygml::CityObject* root : model.getRootCityObjects()) {
    if (root->getType() != CityObjectType::COT_Building) {
      report.count(skipped_key(root->getTypeAsString()));
      continue;
    }
    if (std::optional<Building> b =
            assemble_building(reader.read(*root), path, triangulator, report))
      buildings.push_back(std::move(*b));
  }
  return buildings;
}

}  // namespace berann::bake
