// Aligner/TTS phoneme files for the bindings: the TSV/CSV form the CLI reads,
// `start_s<TAB>end_s<TAB>phoneme[<TAB>stress]` (commas work too; '#' lines are comments).
// The C ABI takes phonemes one by one and has no file parser, so TextGrid or Polly marks must be
// converted first (`lipsync` CLI, or your aligner's TSV export). Allocates: load once per line.
using System;
using System.Collections.Generic;
using System.Globalization;

namespace Lipsync
{
    public static class LipsyncAlignment
    {
        /// <summary>Parses TSV/CSV text; offsetS is added to every time (the audio-clock time the
        /// clip starts at). Throws FormatException naming the line.</summary>
        public static LipsyncPhoneme[] ParseTsv(string text, double offsetS)
        {
            var result = new List<LipsyncPhoneme>();
            if (string.IsNullOrEmpty(text)) return result.ToArray();
            string[] lines = text.Split('\n');
            for (int n = 0; n < lines.Length; n++)
            {
                string line = lines[n].Trim();
                if (line.Length == 0 || line[0] == '#') continue;
                string[] f = line.Split(line.IndexOf('\t') >= 0 ? '\t' : ',');
                double start, end;
                if (f.Length < 2 ||
                    !double.TryParse(f[0].Trim(), NumberStyles.Float, CultureInfo.InvariantCulture, out start) ||
                    !double.TryParse(f[1].Trim(), NumberStyles.Float, CultureInfo.InvariantCulture, out end))
                {
                    if (result.Count == 0 && n == 0) continue; // a header line
                    throw new FormatException("line " + (n + 1) + ": expected start_s, end_s, phoneme: " + line);
                }
                string symbol = f.Length > 2 ? f[2].Trim() : string.Empty;
                // An ARPAbet stress column joins the symbol as its digit (AA + 1 -> AA1).
                if (f.Length > 3 && f[3].Trim().Length == 1 && char.IsDigit(f[3].Trim()[0])) symbol += f[3].Trim();
                result.Add(new LipsyncPhoneme(symbol, start + offsetS, end + offsetS));
            }
            return result.ToArray();
        }
    }
}
