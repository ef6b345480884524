// Lemmatised word tokens → readable sentences (rule table in detokenize.hpp).
#include <gtest/gtest.h>

#include "oad2d/language/detokenize.hpp"

namespace lang = oad2d::language;

TEST(Detokenize, CapitalisesAndEndsWithAPeriod) {
  EXPECT_EQ(lang::detokenize({"a", "person", "walk", "forward"}), "A person walks forward.");
  EXPECT_EQ(lang::detokenize({}), "");
  EXPECT_EQ(lang::detokenize({"stop", "!"}), "Stop!");
  lang::DetokenizeOptions raw;
  raw.inflect = raw.capitalise = raw.period = false;
  EXPECT_EQ(lang::detokenize({"a", "person", "walk", "forward"}, {}, raw), "a person walk forward");
}

TEST(Detokenize, GluesPunctuationAndClitics) {
  EXPECT_EQ(lang::detokenize({"he", "do", "n't", "stop", ",", "then", "it", "'s", "over"}, {}, {false, true, true}),
            "He don't stop, then it's over.");
  EXPECT_EQ(lang::detokenize({"he", "do", "n't", "stop", ",", "then", "it", "'s", "over"}, {},
                             {false, false, false}),
            "he don't stop, then it's over");
}

TEST(Detokenize, InflectsTaggedVerbsByTheRuleTable) {
  // Subject + verbs joined by "and"/"then"; -ing after "while"; bare after "to".
  EXPECT_EQ(lang::detokenize({"a", "man", "walk", "forward", "and", "then", "turn", "around", "while", "wave"},
                             {"DET", "NOUN", "VERB", "ADV", "CCONJ", "ADV", "VERB", "ADV", "SCONJ", "VERB"}),
            "A man walks forward and then turns around while waving.");
  EXPECT_EQ(lang::detokenize({"someone", "bend", "down", "to", "pick", "something", "up"},
                             {"PRON", "VERB", "ADP", "PART", "VERB", "PRON", "ADP"}),
            "Someone bends down to pick something up.");
  // A verb-tagged word after a determiner or another noun is a noun there.
  EXPECT_EQ(lang::detokenize({"a", "woman", "greet", "someone", "with", "a", "wave"},
                             {"DET", "NOUN", "VERB", "PRON", "ADP", "DET", "VERB"}),
            "A woman greets someone with a wave.");
  EXPECT_EQ(lang::detokenize({"a", "person", "make", "a", "quarter", "turn"},
                             {"DET", "NOUN", "VERB", "DET", "NOUN", "VERB"}),
            "A person makes a quarter turn.");
  // "is" + verb → -ing; adverbs keep the verb slot open; plural subjects stay bare.
  EXPECT_EQ(lang::detokenize({"the", "person", "is", "lie", "on", "the", "floor"},
                             {"DET", "NOUN", "AUX", "VERB", "ADP", "DET", "NOUN"}),
            "The person is lying on the floor.");
  EXPECT_EQ(lang::detokenize({"a", "person", "slowly", "sit", "down"}, {"DET", "NOUN", "ADV", "VERB", "ADP"}),
            "A person slowly sits down.");
  EXPECT_EQ(lang::detokenize({"people", "walk", "and", "jog"}, {"NOUN", "VERB", "CCONJ", "VERB"}),
            "People walk and jog.");
  // Words the vocabulary does not tag as verbs are left alone.
  EXPECT_EQ(lang::detokenize({"a", "man", "is", "on", "a", "phone", "call"},
                             {"DET", "NOUN", "AUX", "ADP", "DET", "NOUN", "NOUN"}),
            "A man is on a phone call.");
}

TEST(Detokenize, UntaggedTextInflectsOnlyTheWordAfterTheSubject) {
  EXPECT_EQ(lang::detokenize({"a", "person", "jump", "and", "clap"}), "A person jumps and clap.");
  EXPECT_EQ(lang::detokenize({"a", "person", "slowly", "walk"}), "A person slowly walk.");
}

TEST(Detokenize, ThirdPersonSingularForms) {
  EXPECT_EQ(lang::third_person_singular("walk"), "walks");
  EXPECT_EQ(lang::third_person_singular("be"), "is");
  EXPECT_EQ(lang::third_person_singular("have"), "has");
  EXPECT_EQ(lang::third_person_singular("do"), "does");
  EXPECT_EQ(lang::third_person_singular("go"), "goes");
  EXPECT_EQ(lang::third_person_singular("carry"), "carries");
  EXPECT_EQ(lang::third_person_singular("stay"), "stays");
  EXPECT_EQ(lang::third_person_singular("push"), "pushes");
  EXPECT_EQ(lang::third_person_singular("crouch"), "crouches");
  EXPECT_EQ(lang::third_person_singular("relax"), "relaxes");
  EXPECT_EQ(lang::third_person_singular("toss"), "tosses");
}

TEST(Detokenize, PresentParticipleForms) {
  EXPECT_EQ(lang::present_participle("walk"), "walking");
  EXPECT_EQ(lang::present_participle("wave"), "waving");
  EXPECT_EQ(lang::present_participle("lie"), "lying");
  EXPECT_EQ(lang::present_participle("tie"), "tying");
  EXPECT_EQ(lang::present_participle("see"), "seeing");
  EXPECT_EQ(lang::present_participle("sit"), "sitting");
  EXPECT_EQ(lang::present_participle("step"), "stepping");
  EXPECT_EQ(lang::present_participle("run"), "running");
  EXPECT_EQ(lang::present_participle("open"), "opening");
  EXPECT_EQ(lang::present_participle("bow"), "bowing");
  EXPECT_EQ(lang::present_participle("kneel"), "kneeling");
  EXPECT_EQ(lang::present_participle("be"), "being");
}
