#pragma once
// Word tokens of the motion-to-text model → a readable sentence.
//
// The model speaks HumanML3D's lemmatised token language ("a person walk forward and turn
// left"): nouns and verbs are lemmas, everything else as written, no punctuation. detokenize()
//   1. (inflect) puts verbs back into the form the subject needs, by the rule table below;
//   2. joins the words with single spaces, gluing clitics ("'s", "n't", "'re", ...) and
//      punctuation tokens ("," "." "!" "?" ";" ":") to the word before them;
//   3. (capitalise) upper-cases the first letter; (period) appends "." unless the sentence
//      already ends in . ! or ?.
// An empty token list gives "".
//
// Inflection rules (a small, documented table — not a grammar):
//   * A word is a verb when its tag (from the vocabulary, `pos`) is VERB. Without tags (`pos`
//     empty or all ""), only the first word after a subject counts as a verb.
//   * Subjects in the third person singular: person, man, woman, human, someone, somebody,
//     he, she, it, figure, guy, lady, boy, girl, individual, character, subject, player,
//     dancer. A subject word starts a clause when it is the first word or follows a
//     determiner (a, an, the, this, that) or a clause word (and, then, first, ","); "people",
//     "they", "we", "i", "you" start a plural/non-third-person clause (verbs stay bare).
//   * A verb is inflected only where a clause verb can stand: right after the subject, after
//     "and" / "then" / "or" / ",", or after an adverb (ADV tag, e.g. "slowly walk") that
//     follows one of those. A verb after a determiner or possessive ("with a wave",
//     "his turn") or after another noun ("a quarter turn") is left alone: it is a noun there.
//   * Form: after "to" or a modal (can, could, will, would, shall, should, may, might, must,
//     do, does, did) → bare; after a form of "be" (is, are, was, were, be, been, being, am)
//     or after while, when, before, after, by, without, keep, start, begin, stop, continue,
//     finish, try, spend (any inflection) → -ing; otherwise, with a third-person-singular
//     subject → third person present (-s).
//   * -s: be→is, have→has, do→does, go→goes; consonant + y → -ies; ending in s, sh, ch, x,
//     z or o → -es; else -s.
//   * -ing: be→being, lie→lying, die→dying, tie→tying; ending in "ie" → -ying; ending in a
//     silent e (not ee, ye, oe) → drop it; one-syllable consonant-vowel-consonant words
//     (not ending in w, x, y) double the last consonant (sit→sitting, step→stepping); else -ing.
//   Words already inflected ("walks", "walking") are not touched: a word is only inflected
//   when it is bare, i.e. tagged VERB in the lemmatised vocabulary.
//
//   detokenize({"a", "person", "walk", "forward", "while", "wave"},
//              {"DET", "NOUN", "VERB", "ADV", "SCONJ", "VERB"});
//   // "A person walks forward while waving."
#include <string>
#include <vector>

namespace oad2d::language {

struct DetokenizeOptions {
  bool inflect = true;
  bool capitalise = true;
  bool period = true;
};

// `pos` is empty or one tag per word ("" = unknown).
std::string detokenize(const std::vector<std::string>& words, const std::vector<std::string>& pos = {},
                       const DetokenizeOptions& options = {});

// The two inflections of the table above, exposed for tests.
std::string third_person_singular(const std::string& verb);
std::string present_participle(const std::string& verb);

}  // namespace oad2d::language
