// The files of `aviary social analyze` (docs/formats.md, "Social analysis").
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "aviary/social/social.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

void WriteMatrix(const fs::path& path, const BirdOrder& order, const Eigen::MatrixXd& m,
                 bool integers) {
  std::ostringstream out;
  out << "actor";
  for (const auto& b : order.birds) out << ',' << b.name;
  out << '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out << order.birds[i].name;
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      out << ',' << (integers ? fmt::format("{}", static_cast<long>(m(i, j))) : CsvNumber(m(i, j)));
    }
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// GraphML (http://graphml.graphdrawing.org/): nodes are birds with their name and sex;
// `edges` maps (source row, target row) to the edge's named numeric attributes.
void WriteGraphMl(const fs::path& path, const BirdOrder& order, bool directed,
                  const std::vector<std::string>& attributes,
                  const std::map<std::pair<int, int>, std::vector<double>>& edges) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n"
      << "  <key id=\"name\" for=\"node\" attr.name=\"name\" attr.type=\"string\"/>\n"
      << "  <key id=\"sex\" for=\"node\" attr.name=\"sex\" attr.type=\"string\"/>\n"
      << "  <key id=\"bird_id\" for=\"node\" attr.name=\"bird_id\" attr.type=\"int\"/>\n";
  for (const auto& a : attributes) {
    out << fmt::format("  <key id=\"{0}\" for=\"edge\" attr.name=\"{0}\" attr.type=\"double\"/>\n",
                       a);
  }
  out << fmt::format("  <graph id=\"G\" edgedefault=\"{}\">\n", directed ? "directed" : "undirected");
  for (const auto& b : order.birds) {
    out << fmt::format(
        "    <node id=\"b{}\"><data key=\"name\">{}</data><data key=\"sex\">{}</data>"
        "<data key=\"bird_id\">{}</data></node>\n",
        b.id.value(), XmlEscape(b.name), ToString(b.sex), b.id.value());
  }
  for (const auto& [ends, values] : edges) {
    out << fmt::format("    <edge source=\"b{}\" target=\"b{}\">",
                       order.birds[ends.first].id.value(), order.birds[ends.second].id.value());
    for (std::size_t k = 0; k < attributes.size(); ++k) {
      out << fmt::format("<data key=\"{}\">{}</data>", attributes[k], CsvNumber(values[k]));
    }
    out << "</edge>\n";
  }
  out << "  </graph>\n</graphml>\n";
  WriteFileAtomically(path, out.str());
}

void WriteEthogram(const fs::path& path, const Ethogram& e) {
  std::ostringstream out;
  out << "from,to,count,n_from,probability\n";
  const Eigen::MatrixXd p = e.probability();
  for (Eigen::Index i = 0; i < e.counts.rows(); ++i) {
    for (Eigen::Index j = 0; j < e.counts.cols(); ++j) {
      out << fmt::format("{},{},{},{},{}\n", kEthogramStates[i], kEthogramStates[j],
                         static_cast<long>(e.counts(i, j)), static_cast<long>(e.n(i)),
                         e.n(i) > 0 ? CsvNumber(p(i, j)) : "");
    }
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace

void WriteSocialAnalysis(const SocialInput& input, const InteractionSet& set,
                         const SocialOptions& o, const fs::path& dir, double t0, double t1) {
  const BirdOrder order = MalesFirst(input.birds);
  std::map<long, std::string> name;
  for (const auto& b : input.birds) name[b.id.value()] = b.name;

  {
    std::ostringstream out;
    out << "time,frame,actor,target,type\n";
    for (const auto& e : set.events) {
      if (e.time < t0 || e.time >= t1) continue;
      out << fmt::format("{},{},{},{},{}\n", CsvNumber(e.time), e.frame.value(), e.actor.value(),
                         e.target.value(), ToString(e.type));
    }
    WriteFileAtomically(dir / "events.csv", out.str());
  }
  std::map<std::pair<int, int>, std::vector<double>> interaction_edges;
  const InteractionType types[] = {InteractionType::kApproach, InteractionType::kLeave,
                                   InteractionType::kSong, InteractionType::kStay};
  for (int k = 0; k < 4; ++k) {
    const Eigen::MatrixXd m = CountMatrix(set, order, types[k], t0, t1);
    WriteMatrix(dir / fmt::format("{}.csv", ToString(types[k])), order, m, true);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        if (m(i, j) == 0) continue;
        auto& v = interaction_edges[{static_cast<int>(i), static_cast<int>(j)}];
        v.resize(5, 0.0);
        v[k] = m(i, j);
        v[4] += m(i, j);
      }
    }
  }
  WriteGraphMl(dir / "interactions.graphml", order, true,
               {"approach", "leave", "song", "stay", "weight"}, interaction_edges);

  const auto bonds = FindPairBonds(input, set, o, t0, t1);
  {
    std::ostringstream out;
    out << "female,male,share,songs\n";
    for (const auto& b : bonds) {
      out << fmt::format("{},{},{},{}\n", b.female.value(), b.male.value(), CsvNumber(b.share),
                         b.songs);
    }
    WriteFileAtomically(dir / "pair_bonds.csv", out.str());
  }

  const Ethograms ethograms = TransitionEthograms(input, set, bonds, o, t0, t1);
  WriteEthogram(dir / "ethogram_bonded.csv", ethograms.bonded);
  WriteEthogram(dir / "ethogram_nonbonded.csv", ethograms.nonbonded);
  {
    std::ostringstream out;
    out << "from,to,p_bonded,n_bonded,p_nonbonded,n_nonbonded,difference\n";
    const Eigen::MatrixXd pb = ethograms.bonded.probability();
    const Eigen::MatrixXd pn = ethograms.nonbonded.probability();
    for (Eigen::Index i = 0; i < pb.rows(); ++i) {
      const bool both = ethograms.bonded.n(i) > 0 && ethograms.nonbonded.n(i) > 0;
      for (Eigen::Index j = 0; j < pb.cols(); ++j) {
        out << fmt::format("{},{},{},{},{},{},{}\n", kEthogramStates[i], kEthogramStates[j],
                           ethograms.bonded.n(i) > 0 ? CsvNumber(pb(i, j)) : "",
                           static_cast<long>(ethograms.bonded.n(i)),
                           ethograms.nonbonded.n(i) > 0 ? CsvNumber(pn(i, j)) : "",
                           static_cast<long>(ethograms.nonbonded.n(i)),
                           both ? CsvNumber(pb(i, j) - pn(i, j)) : "");
      }
    }
    WriteFileAtomically(dir / "ethogram_difference.csv", out.str());
  }

  {
    std::ostringstream out;
    out << "bird_id,davids_score,elo,rank_davids,rank_elo\n";
    for (const auto& r : Dominance(input, set, o, t0, t1)) {
      out << fmt::format("{},{},{},{},{}\n", r.bird.value(), CsvNumber(r.davids_score),
                         CsvNumber(r.elo), r.rank_davids, r.rank_elo);
    }
    WriteFileAtomically(dir / "dominance.csv", out.str());
  }

  const Association a = AssociationNetwork(input, o, t0, t1);
  WriteMatrix(dir / "association.csv", a.order, a.sri, false);
  {
    std::ostringstream out;
    out << "bird_id,name,sex,strength,eigenvector_centrality\n";
    for (std::size_t i = 0; i < a.order.birds.size(); ++i) {
      const auto& b = a.order.birds[i];
      out << fmt::format("{},{},{},{},{}\n", b.id.value(), b.name, ToString(b.sex),
                         CsvNumber(a.strength(i)), CsvNumber(a.eigenvector(i)));
    }
    WriteFileAtomically(dir / "network_stats.csv", out.str());
  }
  std::map<std::pair<int, int>, std::vector<double>> association_edges;
  for (Eigen::Index i = 0; i < a.sri.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < a.sri.cols(); ++j) {
      if (a.sri(i, j) > 0) association_edges[{static_cast<int>(i), static_cast<int>(j)}] = {a.sri(i, j)};
    }
  }
  WriteGraphMl(dir / "association.graphml", a.order, false, {"weight"}, association_edges);
}

}  // namespace aviary
