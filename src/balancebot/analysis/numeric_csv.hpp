#pragma once
/// @file numeric_csv.hpp
/// Reading measurement logs: a CSV file with a header row of column names and
/// one row of numbers per sample (the inputs of `motor-id` and `inertia`).
/// Every value of a required column must be a finite number; a bad file is
/// refused with the file, line and column at fault.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

/// Thrown for a measurement log or analysis input that cannot be used; what()
/// names the file, line, column or segment at fault and the reason.
struct MeasurementError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The required columns of a CSV file, each as a vector of the same length.
struct NumericColumns {
  std::string source;                                ///< file name, for messages
  std::map<std::string, std::vector<double>> data;   ///< column name -> values
  std::vector<int> line;                             ///< 1-based file line of each row
  [[nodiscard]] std::size_t rows() const { return line.size(); }
  /// @throws MeasurementError if `name` was not read.
  [[nodiscard]] const std::vector<double>& col(const std::string& name) const;
};

/// Reads `path`: header row (names are trimmed; other columns are ignored), then
/// rows of comma-separated numbers. Blank lines and lines starting with '#' are
/// skipped.
/// @throws MeasurementError if the file cannot be opened, is empty, lacks a
///         required column (all missing ones are named), or a row has too few
///         fields or a value of a required column that is not a finite number
///         ("FILE:LINE: column 'current': ...").
NumericColumns read_numeric_csv(const std::string& path, const std::vector<std::string>& required);

/// A number for a message: 6 significant digits.
std::string measurement_number_text(double v);

/// @throws std::invalid_argument "<what> must be a finite number > 0, got <v>" unless v is finite and > 0.
void require_positive(double v, const char* what);

/// Same, from text; `source_name` names it in messages.
NumericColumns parse_numeric_csv(const std::string& text, const std::string& source_name,
                                 const std::vector<std::string>& required);

}  // namespace bb
