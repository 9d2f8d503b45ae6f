#include "geometry/triangle_mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

double TriangleMesh::area() const {
  std::vector<double> a(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& f = triangles[t];
    a[t] = 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
  }
  return pairwise_sum(a);
}

Vec3 TriangleMesh::normal(std::size_t t) const {
  const auto& f = triangles[t];
  return (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).normalized();
}

void closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double w[3]) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) { w[0] = 1, w[1] = 0, w[2] = 0; return; }  // vertex a
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) { w[0] = 0, w[1] = 1, w[2] = 0; return; }  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {  // edge ab
    const double v = d1 / (d1 - d3);
    w[0] = 1 - v, w[1] = v, w[2] = 0;
    return;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) { w[0] = 0, w[1] = 0, w[2] = 1; return; }  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {  // edge ac
    const double v = d2 / (d2 - d6);
    w[0] = 1 - v, w[1] = 0, w[2] = v;
    return;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {  // edge bc
    const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    w[0] = 0, w[1] = 1 - v, w[2] = v;
    return;
  }
  const double denom = 1.0 / (va + vb + vc);  // inside the face
  const double v = vb * denom, u = vc * denom;
  w[0] = 1 - v - u, w[1] = v, w[2] = u;
}

namespace {

// Merges bit-identical vertices (STL repeats every corner per facet).
class VertexMerger {
 public:
  explicit VertexMerger(TriangleMesh& m) : m_(m) {}
  int add(const Vec3& x) {
    const std::array<double, 3> key = {x.x(), x.y(), x.z()};
    auto [it, inserted] = index_.try_emplace(key, static_cast<int>(m_.vertices.size()));
    if (inserted) m_.vertices.push_back(x);
    return it->second;
  }

 private:
  TriangleMesh& m_;
  std::map<std::array<double, 3>, int> index_;
};

void add_triangle(TriangleMesh& m, const std::array<int, 3>& t, const std::string& where) {
  const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
  SPHFDEM_REQUIRE(input, n.norm() > 0.0, where << "degenerate triangle (zero area)");
  // Finite coordinates can still overflow |n|^2, which grows as |x|^4 (edges above about 1e77 m,
  // e.g. a file in the wrong unit or a wrong scale): normal() would then be NaN or zero, not a
  // unit vector, and the contact would carry it everywhere. Found by fuzzing (issue 14).
  const auto text = [](const Vec3& x) {
    std::ostringstream os;
    os << "(" << x.x() << ", " << x.y() << ", " << x.z() << ")";
    return os.str();
  };
  SPHFDEM_REQUIRE(input, std::isfinite(n.squaredNorm()),
                  where << "the triangle's area overflows (vertices " << text(m.vertices[t[0]]) << ", "
                        << text(m.vertices[t[1]]) << ", " << text(m.vertices[t[2]])
                        << " m after scaling); allowed: edges below about 1e75 m");
  m.triangles.push_back(t);
}

double number(const std::string& token, const std::string& where, const char* what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(token, &used);
    if (used == token.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  SPHFDEM_FAIL(input, where << "expected " << what << " (a finite number), found \"" << token << "\"");
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TriangleMesh read_stl_binary(const std::filesystem::path& file, const std::string& bytes, double scale) {
  TriangleMesh m;
  VertexMerger merge(m);
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = 84 + 50 * static_cast<std::size_t>(i);
    float v[12];
    std::memcpy(v, bytes.data() + at, sizeof v);
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const Vec3 x(v[3 + 3 * k], v[4 + 3 * k], v[5 + 3 * k]);
      SPHFDEM_REQUIRE(input, std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z()),
                      file.string() << ": byte " << at << ": facet " << i << " has a non-finite vertex");
      t[k] = merge.add(scale * x);
    }
    add_triangle(m, t, file.string() + ": byte " + std::to_string(at) + ": facet " + std::to_string(i) + ": ");
  }
  return m;
}

}  // namespace

TriangleMesh read_stl(const std::filesystem::path& file, double scale) {
  std::ifstream in(file, std::ios::binary);
  SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the STL file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  TriangleMesh m;
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50 * static_cast<std::size_t>(count)) {
      m = read_stl_binary(file, bytes, scale);
      SPHFDEM_REQUIRE(input, !m.triangles.empty(), file.string() << ": binary STL with no facets");
      m.source = file.filename().string() + " (binary STL)";
      return m;
    }
  }
  // ASCII: solid / facet normal / outer loop / vertex x3 / endloop / endfacet / endsolid.
  std::istringstream text(bytes);
  SPHFDEM_REQUIRE(input, bytes.rfind("solid", 0) == 0,
                  file.string() << ":1: neither a binary STL (size must be 84 + 50 x facet count) nor an ASCII one "
                                   "(must start with \"solid\")");
  VertexMerger merge(m);
  std::string line;
  int number_of_line = 0;
  std::vector<int> corners;
  bool in_loop = false;
  while (std::getline(text, line)) {
    ++number_of_line;
    const std::string where = file.string() + ":" + std::to_string(number_of_line) + ": ";
    std::istringstream ss(line);
    std::string word;
    if (!(ss >> word)) continue;
    word = lower(word);
    if (word == "vertex") {
      SPHFDEM_REQUIRE(input, in_loop, where << "\"vertex\" outside an \"outer loop\"");
      std::string a, b, c, extra;
      SPHFDEM_REQUIRE(input, static_cast<bool>(ss >> a >> b >> c), where << "\"vertex\" needs three coordinates");
      SPHFDEM_REQUIRE(input, !(ss >> extra), where << "\"vertex\" has more than three coordinates");
      const Vec3 x(number(a, where, "x"), number(b, where, "y"), number(c, where, "z"));
      corners.push_back(merge.add(scale * x));
    } else if (word == "outer") {
      SPHFDEM_REQUIRE(input, !in_loop, where << "\"outer loop\" inside another loop");
      in_loop = true;
      corners.clear();
    } else if (word == "endloop") {
      SPHFDEM_REQUIRE(input, in_loop && corners.size() == 3,
                      where << "a facet's loop has " << corners.size() << " vertices; allowed: 3");
      add_triangle(m, {corners[0], corners[1], corners[2]}, where);
      in_loop = false;
    } else if (word == "solid" || word == "facet" || word == "endfacet" || word == "endsolid") {
      continue;
    } else {
      SPHFDEM_FAIL(input, where << "unexpected \"" << word << "\" in an ASCII STL file");
    }
  }
  SPHFDEM_REQUIRE(input, !in_loop, file.string() << ": the file ends inside a facet");
  SPHFDEM_REQUIRE(input, !m.triangles.empty(), file.string() << ": ASCII STL with no facets");
  m.source = file.filename().string() + " (ASCII STL)";
  return m;
}

TriangleMesh read_obj(const std::filesystem::path& file, double scale) {
  std::ifstream in(file);
  SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the OBJ file");
  TriangleMesh m;
  std::string line;
  int number_of_line = 0;
  while (std::getline(in, line)) {
    ++number_of_line;
    const std::string where = file.string() + ":" + std::to_string(number_of_line) + ": ";
    std::istringstream ss(line);
    std::string word;
    if (!(ss >> word) || word[0] == '#') continue;
    if (word == "v") {
      std::string a, b, c;
      SPHFDEM_REQUIRE(input, static_cast<bool>(ss >> a >> b >> c), where << "\"v\" needs three coordinates");
      m.vertices.push_back(scale * Vec3(number(a, where, "x"), number(b, where, "y"), number(c, where, "z")));
    } else if (word == "f") {
      std::vector<int> corners;
      for (std::string token; ss >> token;) {
        const std::string index = token.substr(0, token.find('/'));
        long i = 0;
        try {
          std::size_t used = 0;
          i = std::stol(index, &used);
          SPHFDEM_REQUIRE(input, used == index.size(), where << "bad vertex index \"" << token << "\"");
        } catch (const std::logic_error&) {
          SPHFDEM_FAIL(input, where << "bad vertex index \"" << token << "\"");
        }
        const long n = static_cast<long>(m.vertices.size());
        const long resolved = i > 0 ? i - 1 : n + i;  // 1-based, or relative (negative)
        SPHFDEM_REQUIRE(input, i != 0 && resolved >= 0 && resolved < n,
                        where << "vertex index " << i << " out of range; " << n << " vertices so far");
        corners.push_back(static_cast<int>(resolved));
      }
      SPHFDEM_REQUIRE(input, corners.size() >= 3, where << "a face needs at least 3 vertices, has " << corners.size());
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) add_triangle(m, {corners[0], corners[k], corners[k + 1]}, where);
    }
  }
  SPHFDEM_REQUIRE(input, !m.triangles.empty(), file.string() << ": OBJ file with no faces");
  m.source = file.filename().string() + " (OBJ)";
  return m;
}

TriangleMesh read_surface(const std::filesystem::path& file, double scale) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".stl") return read_stl(file, scale);
  if (ext == ".obj") return read_obj(file, scale);
  SPHFDEM_FAIL(input, file.string() << ": surface files must be .stl or .obj, not \"" << ext << "\"");
}

TriangleMesh rectangle_mesh(const Vec3& corner, const Vec3& e1, const Vec3& e2) {
  TriangleMesh m;
  m.vertices = {corner, corner + e1, corner + e1 + e2, corner + e2};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.source = "rectangle";
  return m;
}

TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(Vec3((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z()));
  // Faces as quads (outward, counter-clockwise seen from outside), two triangles each.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  m.source = "box";
  return m;
}

}  // namespace sphfdem
