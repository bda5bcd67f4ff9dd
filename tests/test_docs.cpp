// The README documents what the programs do: each app's -h lists the same
// options as its README section (Programs), and the help's defaults appear
// in the README's row of that option.
#include "test_support.h"

#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace {
/** Every option name ("-name", a letter first) in \a text that stands as a
 * word: at the start, after a space, a backtick or one of ( [ | , /. */
std::set<std::string>
optionTokens (const std::string& text)
{
  static const std::regex option (R"((^|[\s`(\[|,/])(-[A-Za-z][A-Za-z0-9_]*))");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator (text.begin(), text.end(), option);
       it != std::sregex_iterator();
       ++it)
    names.insert ((*it)[2].str());
  names.erase ("-h");
  return names;
}

/** The README's "### `pcl_live_cluster_NAME ..." section, its heading (the
 * usage line) included, up to the next heading. */
std::string
readmeSection (const std::string& readme, const std::string& app)
{
  const std::string heading = "### `" + app + " ";
  const std::size_t at = readme.find (heading);
  if (at == std::string::npos)
    return {};
  std::size_t end = readme.find ('\n', at);
  while (end != std::string::npos && end + 1 < readme.size() && readme[end + 1] != '#')
    end = readme.find ('\n', end + 1);
  return readme.substr (at, end == std::string::npos ? std::string::npos : end - at);
}

/** The text `app -h` prints (stdout and stderr) and its exit code. */
std::string
helpOf (const std::string& app, const fs::path& dir, int& rc)
{
  const fs::path log = dir / (app + ".help");
  rc = plc_test::runApp (app, "-h", log);
  return plc_test::readFile (log);
}

std::string
joined (const std::set<std::string>& names)
{
  std::string s;
  for (const auto& n : names)
    s += (s.empty() ? "" : " ") + n;
  return s;
}

/** The help lines of \a help, each joined with its continuation lines (those
 * indented deeper than the option column), keyed by every option it names
 * at its start. */
std::map<std::string, std::string>
helpEntries (const std::string& help)
{
  std::map<std::string, std::string> entries;
  std::istringstream in (help);
  std::vector<std::string> lines;
  for (std::string line; std::getline (in, line);)
    lines.push_back (line);
  static const std::regex head (R"(^\s+(-[A-Za-z]))");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!std::regex_search (lines[i], head))
      continue;
    std::string entry = lines[i];
    for (std::size_t j = i + 1;
         j < lines.size() && !std::regex_search (lines[j], head) &&
         lines[j].find_first_not_of (' ') > lines[i].find_first_not_of (' ') + 4;
         ++j)
      entry += " " + lines[j].substr (lines[j].find_first_not_of (' '));
    // The options named before the description (": " or two spaces).
    std::size_t colon = entry.find (" : ");
    if (colon == std::string::npos)
      colon = entry.find (": ");
    const std::string names =
        entry.substr (0, colon == std::string::npos ? entry.size() : colon);
    for (const auto& n : optionTokens (names))
      entries.emplace (n, entry);
  }
  return entries;
}

const char* const kApps[] = {
    "pcl_live_cluster_keyframe",
    "pcl_live_cluster_sequence",
    "pcl_live_cluster_mcl",
    "pcl_live_cluster_eval",
    "pcl_live_cluster_synthetic",
    "pcl_live_cluster_render",
    "pcl_live_cluster_live",
#ifdef PLC_HAVE_MCL_MPI // optional: built with PLC_WITH_MPI
    "pcl_live_cluster_mcl_mpi",
#endif
};
} // namespace

TEST (Docs, HelpExitsZeroAndListsTheOptionsOfTheReadmeSection)
{
  const std::string readme =
      plc_test::readFile (fs::path (PLC_SOURCE_DIR) / "README.md");
  ASSERT_FALSE (readme.empty());
  const fs::path dir = plc_test::tempDir ("docs_help");
  for (const std::string app : kApps) {
    int rc = 0;
    const std::string help = helpOf (app, dir, rc);
    EXPECT_EQ (rc, 0) << app << " -h: help is not an error\n" << help;
    const std::string section = readmeSection (readme, app);
    ASSERT_FALSE (section.empty())
        << "README.md has no section \"### `" << app << " ...\"";
    const std::set<std::string> in_help = optionTokens (help),
                                in_readme = optionTokens (section);
    EXPECT_GE (in_help.size(), 3u) << app << " -h names almost no option:\n" << help;
    std::set<std::string> only_help, only_readme;
    for (const auto& o : in_help)
      if (!in_readme.count (o))
        only_help.insert (o);
    for (const auto& o : in_readme)
      if (!in_help.count (o))
        only_readme.insert (o);
    EXPECT_TRUE (only_help.empty())
        << app
        << ": options in -h but not in its README section: " << joined (only_help);
    EXPECT_TRUE (only_readme.empty())
        << app
        << ": options in its README section but not in -h: " << joined (only_readme);
  }
}

TEST (Docs, TheReadmeGivesTheDefaultsTheHelpGives)
{
  // For every help entry "(default X)" / "(default: X)", the README line that
  // names the option (its table row) holds X.
  const std::string readme =
      plc_test::readFile (fs::path (PLC_SOURCE_DIR) / "README.md");
  const fs::path dir = plc_test::tempDir ("docs_defaults");
  static const std::regex default_value (R"(\(default:? ([^;,)\s]+))");
  std::size_t checked = 0;
  for (const std::string app : kApps) {
    int rc = 0;
    const std::string help = helpOf (app, dir, rc);
    const std::string section = readmeSection (readme, app);
    for (const auto& [option, entry] : helpEntries (help)) {
      std::smatch m;
      if (!std::regex_search (entry, m, default_value))
        continue;
      const std::string value = m[1].str();
      // The README lines of the section that name this option.
      std::istringstream lines (section);
      bool named = false, found = false;
      for (std::string line; std::getline (lines, line);) {
        if (!optionTokens (line).count (option))
          continue;
        named = true;
        found = found || line.find (value) != std::string::npos;
      }
      if (!named)
        continue; // the option test above reports it
      ++checked;
      EXPECT_TRUE (found) << app << " " << option << ": -h gives the default " << value
                          << ", the README lines naming " << option << " do not";
    }
  }
  EXPECT_GE (checked, 20u)
      << "few defaults compared: is the help format still (default X)?";
}
