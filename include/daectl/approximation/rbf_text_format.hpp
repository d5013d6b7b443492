#pragma once
/// \file
/// The text file format of the Gaussian RBF network (rbf_network.hpp): what
/// `GaussianRbf::save`, `save_to_file`, `load` and `load_from_file` write and read.
///
/// **File format** (version 1, plain text, one record per line, single spaces; values with 17
/// significant digits, the `%.17g` format, written by `std::to_chars` and read by
/// `std::from_chars`, both exact and locale-independent, so a reloaded network has the same
/// parameters bit for bit and gives bit-identical outputs; `<n> <p> <m>` are the sizes):
/// \code
///   daectl-rbf 1
///   sizes <n> <p> <m>
///   input_min <n values>
///   input_max <n values>
///   output_min <p values>
///   output_max <p values>
///   widths <m values>
///   centre 0 <n values>          (m lines, indices 0 … m−1, normalised units)
///   ...
///   weight 0 <p values>          (m lines, row j of W)
///   ...
///   bias <p values>              (row m of W)
///   end
/// \endcode
/// Loading validates every line (keyword, index, count, numbers, finiteness, min ≤ max,
/// b_j > 0, sizes against the template) and throws std::runtime_error
/// "rbf file '<name>', line <k>: <what was expected, what was found>". Nothing but blank lines
/// may follow `end`, so a truncated file is always detected.

#include <Eigen/Core>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "daectl/approximation/detail/rbf_parameters.hpp"
#include "daectl/approximation/detail/rbf_text_records.hpp"
#include "daectl/approximation/rbf_network.hpp"

namespace daectl::approximation::detail {

/// `GaussianRbf::save`, `save_to_file`, `load` and `load_from_file`, on the network's public
/// interface.
template <class Network>
struct RbfTextFormat {
  static void save(const Network& net, std::ostream& out) {
    const Eigen::Index m = net.num_centres();
    std::string s;
    s.reserve(static_cast<std::size_t>(m * (Network::kNumInputs + Network::kNumOutputs + 3) * 25 + 512));
    auto values = [&s](const auto& v) {
      for (Eigen::Index k = 0; k < v.size(); ++k) {
        s += ' ';
        s += exact_text(v(k));
      }
      s += '\n';
    };
    s += std::string(kRbfMagic) + " " + std::to_string(kRbfFormatVersion) + "\n";
    s += "sizes " + std::to_string(Network::kNumInputs) + " " + std::to_string(Network::kNumOutputs) + " " +
         std::to_string(m) + "\n";
    s += "input_min";
    values(net.input_scaling().min);
    s += "input_max";
    values(net.input_scaling().max);
    s += "output_min";
    values(net.output_scaling().min);
    s += "output_max";
    values(net.output_scaling().max);
    s += "widths";
    values(net.widths());
    for (Eigen::Index j = 0; j < m; ++j) {
      s += "centre " + std::to_string(j);
      values(net.centres().row(j));
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      s += "weight " + std::to_string(j);
      values(net.weights().row(j));
    }
    s += "bias";
    values(net.weights().row(m));
    s += "end\n";
    out << s;
    out.flush();
    if (!out) throw std::runtime_error("GaussianRbf::save: writing the network failed");
  }

  /// Writes `<path>.partial` and renames it to `path` only when complete, so an existing file is
  /// never truncated and a failed write (a full disk) never leaves a short file under `path`.
  /// Throws std::runtime_error naming the path and the system's reason.
  static void save_to_file(const Network& net, const std::string& path) {
    const std::string partial = path + ".partial";
    auto fail = [&](const std::string& what) {
      const int err = errno;
      std::remove(partial.c_str());
      throw std::runtime_error("GaussianRbf::save_to_file: " + what + ": " + std::strerror(err) + " ('" + path +
                               "' is unchanged)");
    };
    errno = 0;
    std::ofstream out(partial, std::ios::out | std::ios::trunc);
    if (!out) fail("cannot open '" + partial + "' for writing");
    try {
      save(net, out);
    } catch (const std::runtime_error&) {
      fail("writing '" + partial + "' failed");
    }
    out.close();
    if (!out) fail("writing '" + partial + "' failed");
    if (std::rename(partial.c_str(), path.c_str()) != 0) fail("cannot rename '" + partial + "' to '" + path + "'");
  }

  /// Bytes from the read position to the end of a seekable stream; −1 if it cannot tell.
  static long long remaining_bytes(std::istream& in) {
    // At the end already (the sizes line was the last, without a newline): tellg would fail
    // on the eof state and the stream would look unseekable.
    if (in.eof()) return 0;
    const std::istream::pos_type here = in.tellg();
    if (here == std::istream::pos_type(-1)) {
      in.clear();
      return -1;
    }
    in.seekg(0, std::ios::end);
    const std::istream::pos_type end = in.tellg();
    in.seekg(here);
    if (end == std::istream::pos_type(-1) || !in) {
      in.clear();
      in.seekg(here);
      return -1;
    }
    return static_cast<long long>(end - here);
  }

  static Network load(std::istream& in, const std::string& name) {
    RbfTextReader rd(in, name);
    {
      const std::string expected = "'" + std::string(kRbfMagic) + " " +
                                   std::to_string(kRbfFormatVersion) + "'";
      const std::vector<std::string_view>& tok = rd.next("header " + expected);
      if (tok[0] != kRbfMagic) {
        rd.fail("expected magic word '" + std::string(kRbfMagic) + "', found '" + quoted_token(tok[0]) + "'");
      }
      long long version = 0;
      if (tok.size() != 2 || !RbfTextReader::parse_int(tok[1], version)) {
        rd.fail("expected header " + expected + ", found a malformed version");
      }
      if (version != kRbfFormatVersion) {
        rd.fail("unsupported format version " + std::to_string(version) + " (this build reads version " +
                std::to_string(kRbfFormatVersion) + ")");
      }
    }
    long long sizes[3] = {0, 0, 0};
    {
      const std::vector<std::string_view>& tok = rd.next("'sizes <inputs> <outputs> <centres>'");
      if (tok[0] != "sizes") {
        rd.fail("expected 'sizes <inputs> <outputs> <centres>', found '" + quoted_token(tok[0]) + "'");
      }
      if (tok.size() != 4) {
        rd.fail("expected 3 sizes (inputs, outputs, centres), found " + std::to_string(tok.size() - 1));
      }
      const char* names[3] = {"inputs", "outputs", "centres"};
      for (std::size_t k = 0; k < 3; ++k) {
        if (!RbfTextReader::parse_int(tok[k + 1], sizes[k]) || sizes[k] < 0) {
          rd.fail(std::string("expected a non-negative integer number of ") + names[k] + ", found '" +
                  quoted_token(tok[k + 1]) + "'");
        }
      }
      if (sizes[0] != Network::kNumInputs) {
        rd.fail("the file has " + std::to_string(sizes[0]) + " inputs, this network type has " +
                std::to_string(Network::kNumInputs));
      }
      if (sizes[1] != Network::kNumOutputs) {
        rd.fail("the file has " + std::to_string(sizes[1]) + " outputs, this network type has " +
                std::to_string(Network::kNumOutputs));
      }
      if constexpr (Network::kNumCentres != Eigen::Dynamic) {
        if (sizes[2] != Network::kNumCentres) {
          rd.fail("the file has " + std::to_string(sizes[2]) + " centres, this network type has " +
                  std::to_string(Network::kNumCentres));
        }
      } else if (sizes[2] < 1) {
        rd.fail("a network needs at least one centre, found 0");
      } else if (sizes[2] > kRbfMaxCentres) {
        rd.fail("implausible number of centres " + std::to_string(sizes[2]) + " (limit " +
                std::to_string(kRbfMaxCentres) + ")");
      }
    }
    const auto m = static_cast<Eigen::Index>(sizes[2]);
    // The longest valid record is the widths line: m numbers of at most 24 characters each
    // (%.17g of a double) plus the keyword; no line of this file may be longer.
    const auto widest = std::max<long long>({sizes[0], sizes[1], sizes[2]});
    rd.set_max_line_length(static_cast<std::size_t>(64 + 26 * widest));
    // Nothing is allocated from the declared count alone: the widths are stored once their line
    // holds m numbers, the centres and weights grow with the records read. A file of m centres
    // holds at least 2m lines of a few bytes each: a count the rest of a seekable stream cannot
    // hold is refused at once.
    if constexpr (Network::kNumCentres == Eigen::Dynamic) {
      if (const long long left = remaining_bytes(in); left >= 0) {
        const long long least = 8 * sizes[2];
        if (left < least) {
          rd.fail("the file declares " + std::to_string(sizes[2]) + " centres but has only " + std::to_string(left) +
                  " bytes left (at least " + std::to_string(least) + " needed): truncated or corrupt");
        }
      }
    }
    constexpr bool kDynamic = Network::kNumCentres == Eigen::Dynamic;
    RbfParameters<Network> p(kDynamic ? 0 : m);
    rd.record("input_min", -1, Network::kNumInputs, "input minima", p.input_scaling.min.data());
    rd.record("input_max", -1, Network::kNumInputs, "input maxima", p.input_scaling.max.data());
    for (int k = 0; k < Network::kNumInputs; ++k) {
      if (!(p.input_scaling.max(k) >= p.input_scaling.min(k))) {
        rd.fail("input maximum " + std::to_string(k) + " (" + exact_text(p.input_scaling.max(k)) +
                ") is below the input minimum (" + exact_text(p.input_scaling.min(k)) + ")");
      }
    }
    rd.record("output_min", -1, Network::kNumOutputs, "output minima", p.output_scaling.min.data());
    rd.record("output_max", -1, Network::kNumOutputs, "output maxima", p.output_scaling.max.data());
    for (int k = 0; k < Network::kNumOutputs; ++k) {
      if (!(p.output_scaling.max(k) >= p.output_scaling.min(k))) {
        rd.fail("output maximum " + std::to_string(k) + " (" +
                exact_text(p.output_scaling.max(k)) + ") is below the output minimum (" +
                exact_text(p.output_scaling.min(k)) + ")");
      }
    }
    rd.expect_record("widths", -1, m, "widths");
    if constexpr (kDynamic) p.widths.resize(m);
    rd.record_values(m, "widths", p.widths.data());
    for (Eigen::Index j = 0; j < m; ++j) {
      if (!(p.widths(j) > 0.0)) {
        rd.fail("width " + std::to_string(j) + " must be positive, found " + exact_text(p.widths(j)));
      }
      if (!(p.widths(j) >= 1e-150)) {  // the network's own bound: −1/(2 b²) must be finite
        rd.fail("width " + std::to_string(j) + " must be at least 1e-150, found " + exact_text(p.widths(j)));
      }
    }
    // Row-major as read; copied into the parameter block once the last record is in.
    std::vector<double> centre_rows;
    std::vector<double> weight_rows;
    double c[Network::kNumInputs];
    for (Eigen::Index j = 0; j < m; ++j) {
      rd.record("centre", j, Network::kNumInputs, "centre coordinates", c);
      centre_rows.insert(centre_rows.end(), c, c + Network::kNumInputs);
    }
    double w[Network::kNumOutputs];
    for (Eigen::Index j = 0; j <= m; ++j) {
      if (j < m) {
        rd.record("weight", j, Network::kNumOutputs, "weights", w);
      } else {
        rd.record("bias", -1, Network::kNumOutputs, "bias weights", w);
      }
      weight_rows.insert(weight_rows.end(), w, w + Network::kNumOutputs);
    }
    {
      const std::vector<std::string_view>& tok = rd.next("'end'");
      if (tok.size() != 1 || tok[0] != "end") {
        std::string found;
        for (std::size_t k = 0; k < tok.size() && k < 4; ++k) found += (k ? " " : "") + quoted_token(tok[k]);
        if (tok.size() > 4) found += " ... (" + std::to_string(tok.size()) + " tokens)";
        rd.fail("expected 'end', found '" + found + "'");
      }
    }
    rd.expect_eof();
    if constexpr (kDynamic) {
      p.centres.resize(m, Network::kNumInputs);
      p.weights.resize(m + 1, Network::kNumOutputs);
    }
    std::size_t next = 0;
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index k = 0; k < Network::kNumInputs; ++k) p.centres(j, k) = centre_rows[next++];
    }
    next = 0;
    for (Eigen::Index j = 0; j <= m; ++j) {
      for (Eigen::Index k = 0; k < Network::kNumOutputs; ++k) p.weights(j, k) = weight_rows[next++];
    }
    return p.network();
  }

  static Network load_from_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("rbf file '" + path + "': cannot open for reading");
    return load(in, path);
  }
};

}  // namespace daectl::approximation::detail
