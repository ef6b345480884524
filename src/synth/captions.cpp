// Caption lexicon, tagger and templates (contract in captions.hpp).
#include "oad2d/synth/captions.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <unordered_map>

#include "oad2d/core/error.hpp"

namespace oad2d::synth {

// ---- lexicon --------------------------------------------------------------------------------

const std::vector<LexEntry>& lexicon() {
  static const std::vector<LexEntry> k = {
      // determiners, pronouns, conjunctions, particles
      {"a", "a", "DET"}, {"an", "an", "DET"}, {"the", "the", "DET"}, {"his", "his", "DET"},
      {"her", "her", "DET"}, {"their", "their", "DET"}, {"both", "both", "DET"},
      {"some", "some", "DET"}, {"all", "all", "DET"},
      {"he", "he", "PRON"}, {"she", "she", "PRON"}, {"it", "it", "PRON"},
      {"someone", "someone", "PRON"}, {"something", "something", "PRON"},
      {"himself", "himself", "PRON"}, {"herself", "herself", "PRON"},
      {"themselves", "themselves", "PRON"},
      {"and", "and", "CCONJ"}, {"as", "as", "SCONJ"}, {"if", "if", "SCONJ"},
      {"while", "while", "SCONJ"}, {"is", "is", "AUX"}, {"hello", "hello", "INTJ"},
      {"ninety", "ninety", "NUM"}, {"two", "two", "NUM"},
      // adpositions (spaCy maps particles, RP, to ADP as well)
      {"in", "in", "ADP"}, {"on", "on", "ADP"}, {"onto", "onto", "ADP"}, {"into", "into", "ADP"},
      {"from", "from", "ADP"}, {"with", "with", "ADP"}, {"of", "of", "ADP"}, {"at", "at", "ADP"},
      {"for", "for", "ADP"}, {"over", "over", "ADP"}, {"above", "above", "ADP"},
      {"by", "by", "ADP"}, {"up", "up", "ADP"}, {"down", "down", "ADP"}, {"out", "out", "ADP"},
      {"off", "off", "ADP"},
      // context-dependent (tag decided in tag_caption)
      {"to", "to", "ADP"}, {"left", "left", "ADV"}, {"right", "right", "ADV"},
      {"back", "back", "ADV"}, {"straight", "straight", "ADV"}, {"around", "around", "ADV"},
      // adverbs
      {"forward", "forward", "ADV"}, {"backward", "backward", "ADV"}, {"ahead", "ahead", "ADV"},
      {"away", "away", "ADV"}, {"then", "then", "ADV"}, {"first", "first", "ADV"},
      {"slowly", "slowly", "ADV"}, {"quickly", "quickly", "ADV"}, {"gradually", "gradually", "ADV"},
      {"sideways", "sideways", "ADV"}, {"unsteadily", "unsteadily", "ADV"},
      {"repeatedly", "repeatedly", "ADV"}, {"tiredly", "tiredly", "ADV"},
      {"loudly", "loudly", "ADV"}, {"together", "together", "ADV"}, {"once", "once", "ADV"},
      {"twice", "twice", "ADV"}, {"wide", "wide", "ADV"}, {"high", "high", "ADV"},
      // adjectives
      {"several", "several", "ADJ"}, {"few", "few", "ADJ"}, {"full", "full", "ADJ"},
      {"whole", "whole", "ADJ"}, {"steady", "steady", "ADJ"}, {"easy", "easy", "ADJ"},
      {"fast", "fast", "ADJ"}, {"other", "other", "ADJ"}, {"lower", "lower", "ADJ"},
      {"vertical", "vertical", "ADJ"}, {"unsteady", "unsteady", "ADJ"}, {"drunk", "drunk", "ADJ"},
      {"sick", "sick", "ADJ"}, {"nauseous", "nauseous", "ADJ"}, {"hot", "hot", "ADJ"},
      {"confused", "confused", "ADJ"}, {"dizzy", "dizzy", "ADJ"},
      // nouns
      {"person", "person", "NOUN"}, {"man", "man", "NOUN"}, {"woman", "woman", "NOUN"},
      {"human", "human", "NOUN"}, {"steps", "step", "NOUN"}, {"line", "line", "NOUN"},
      {"curve", "curve", "NOUN"}, {"circle", "circle", "NOUN"}, {"pace", "pace", "NOUN"},
      {"place", "place", "NOUN"}, {"way", "way", "NOUN"}, {"quarter", "quarter", "NOUN"},
      {"turn", "turn", "NOUN"}, {"degrees", "degree", "NOUN"}, {"chair", "chair", "NOUN"},
      {"seat", "seat", "NOUN"}, {"body", "body", "NOUN"}, {"knees", "knee", "NOUN"},
      {"thighs", "thigh", "NOUN"}, {"ground", "ground", "NOUN"}, {"floor", "floor", "NOUN"},
      {"object", "object", "NOUN"}, {"box", "box", "NOUN"}, {"hand", "hand", "NOUN"},
      {"hands", "hand", "NOUN"}, {"arm", "arm", "NOUN"}, {"arms", "arm", "NOUN"},
      {"air", "air", "NOUN"}, {"wave", "wave", "NOUN"}, {"cup", "cup", "NOUN"},
      {"glass", "glass", "NOUN"}, {"mouth", "mouth", "NOUN"}, {"water", "water", "NOUN"},
      {"sip", "sip", "NOUN"}, {"sips", "sip", "NOUN"}, {"drink", "drink", "NOUN"},
      {"phone", "phone", "NOUN"}, {"call", "call", "NOUN"}, {"ear", "ear", "NOUN"},
      {"shelf", "shelf", "NOUN"}, {"toes", "toe", "NOUN"}, {"head", "head", "NOUN"},
      {"shoe", "shoe", "NOUN"}, {"shoelace", "shoelace", "NOUN"},
      {"shoelaces", "shoelace", "NOUN"}, {"foot", "foot", "NOUN"}, {"feet", "foot", "NOUN"},
      {"jump", "jump", "NOUN"}, {"room", "room", "NOUN"}, {"side", "side", "NOUN"},
      {"sides", "side", "NOUN"}, {"top", "top", "NOUN"}, {"watch", "watch", "NOUN"},
      {"wristwatch", "wristwatch", "NOUN"}, {"wrist", "wrist", "NOUN"}, {"time", "time", "NOUN"},
      {"times", "time", "NOUN"}, {"balance", "balance", "NOUN"}, {"face", "face", "NOUN"},
      {"pain", "pain", "NOUN"}, {"headache", "headache", "NOUN"}, {"temples", "temple", "NOUN"},
      {"forehead", "forehead", "NOUN"}, {"chest", "chest", "NOUN"}, {"neck", "neck", "NOUN"},
      {"stomach", "stomach", "NOUN"}, {"nose", "nose", "NOUN"}, {"tissue", "tissue", "NOUN"},
      {"front", "front", "NOUN"},
      // verbs (third person singular and -ing forms; base forms after "to")
      {"walks", "walk", "VERB"}, {"jogs", "jog", "VERB"}, {"runs", "run", "VERB"},
      {"takes", "take", "VERB"}, {"turns", "turn", "VERB"}, {"turning", "turn", "VERB"},
      {"comes", "come", "VERB"}, {"spins", "spin", "VERB"}, {"faces", "face", "VERB"},
      {"makes", "make", "VERB"}, {"sits", "sit", "VERB"}, {"lowers", "lower", "VERB"},
      {"bends", "bend", "VERB"}, {"stands", "stand", "VERB"}, {"gets", "get", "VERB"},
      {"rises", "rise", "VERB"}, {"pushes", "push", "VERB"}, {"picks", "pick", "VERB"},
      {"pick", "pick", "VERB"}, {"reaches", "reach", "VERB"}, {"lifts", "lift", "VERB"},
      {"waves", "wave", "VERB"}, {"raises", "raise", "VERB"}, {"greets", "greet", "VERB"},
      {"drinks", "drink", "VERB"}, {"brings", "bring", "VERB"}, {"talks", "talk", "VERB"},
      {"holds", "hold", "VERB"}, {"holding", "hold", "VERB"}, {"answers", "answer", "VERB"},
      {"puts", "put", "VERB"}, {"ties", "tie", "VERB"}, {"tie", "tie", "VERB"},
      {"crouches", "crouch", "VERB"}, {"claps", "clap", "VERB"}, {"applauds", "applaud", "VERB"},
      {"jumps", "jump", "VERB"}, {"leaps", "leap", "VERB"}, {"does", "do", "VERB"},
      {"looks", "look", "VERB"}, {"look", "look", "VERB"}, {"glances", "glance", "VERB"},
      {"scratches", "scratch", "VERB"}, {"checks", "check", "VERB"}, {"check", "check", "VERB"},
      {"sneezes", "sneeze", "VERB"}, {"covers", "cover", "VERB"}, {"coughs", "cough", "VERB"},
      {"staggers", "stagger", "VERB"}, {"stumbles", "stumble", "VERB"}, {"sways", "sway", "VERB"},
      {"loses", "lose", "VERB"}, {"falls", "fall", "VERB"}, {"trips", "trip", "VERB"},
      {"collapses", "collapse", "VERB"}, {"faints", "faint", "VERB"}, {"lies", "lie", "VERB"},
      {"lying", "lie", "VERB"}, {"ends", "end", "VERB"}, {"has", "have", "VERB"},
      {"presses", "press", "VERB"}, {"clutches", "clutch", "VERB"}, {"hunches", "hunch", "VERB"},
      {"rubs", "rub", "VERB"}, {"arches", "arch", "VERB"}, {"massages", "massage", "VERB"},
      {"tilts", "tilt", "VERB"}, {"rolls", "roll", "VERB"}, {"vomits", "vomit", "VERB"},
      {"vomit", "vomit", "VERB"}, {"feels", "feel", "VERB"}, {"throws", "throw", "VERB"},
      {"leans", "lean", "VERB"}, {"fans", "fan", "VERB"}, {"cool", "cool", "VERB"},
      {"yawns", "yawn", "VERB"}, {"opens", "open", "VERB"}, {"stretches", "stretch", "VERB"},
      {"blows", "blow", "VERB"}, {"wipes", "wipe", "VERB"}, {"seems", "seem", "VERB"},
  };
  return k;
}

const LexEntry* lookup_word(const std::string& w) {
  static const std::unordered_map<std::string, const LexEntry*> index = [] {
    std::unordered_map<std::string, const LexEntry*> m;
    for (const auto& e : lexicon()) m[e.word] = &e;
    return m;
  }();
  const auto it = index.find(w);
  return it == index.end() ? nullptr : it->second;
}

namespace {

std::vector<std::string> words_of(const std::string& text) {
  std::string clean;
  for (char ch : text) {
    if (ch == ',' || ch == '.' || ch == ';' || ch == '!' || ch == '?') clean += ' ';
    else clean += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  std::istringstream in(clean);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

bool is_base_verb(const LexEntry* e) {
  return e && std::string(e->pos) == "VERB" && std::string(e->word) == e->lemma;
}

}  // namespace

std::vector<std::string> tag_caption(const std::string& text) {
  const std::vector<std::string> w = words_of(text);
  std::vector<const LexEntry*> e(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    e[i] = lookup_word(w[i]);
    if (!e[i]) throw Error("synth captions: word '" + w[i] + "' is not in the lexicon (\"" + text + "\")");
  }
  auto pos_at = [&](std::size_t i) -> std::string {
    return i < e.size() ? e[i]->pos : std::string();
  };
  std::vector<std::string> out;
  for (std::size_t i = 0; i < w.size(); ++i) {
    std::string pos = e[i]->pos;
    const std::string next = pos_at(i + 1);
    const std::string prev = i > 0 ? pos_at(i - 1) : std::string();
    const std::string& word = w[i];
    if (word == "to") {
      pos = (i + 1 < e.size() && is_base_verb(e[i + 1])) ? "PART" : "ADP";
    } else if (word == "left" || word == "right") {
      pos = next == "NOUN" ? "ADJ" : (i > 0 && w[i - 1] == "the" ? "NOUN" : "ADV");
    } else if (word == "back") {
      pos = (prev == "DET" || prev == "ADJ" || next == "NOUN") ? "NOUN" : "ADV";
    } else if (word == "straight") {
      pos = next == "NOUN" ? "ADJ" : "ADV";
    } else if (word == "around") {
      pos = next == "DET" ? "ADP" : "ADV";
    }
    const bool lemmatise = (pos == "NOUN" || pos == "VERB") && word != "left";
    out.push_back((lemmatise ? std::string(e[i]->lemma) : word) + "/" + pos);
  }
  return out;
}

ClipCaption make_caption(const std::string& text, double start, double end) {
  ClipCaption c;
  c.text = text;
  c.tokens = tag_caption(text);
  c.start = start;
  c.end = end;
  return c;
}

// ---- templates ------------------------------------------------------------------------------

namespace {

struct Template {
  const char* when;  // "" always; "key=v1|v2" alternatives; "&" joins conditions
  const char* text;
};

const std::vector<Template>& templates(ActionId a) {
  static const std::vector<std::vector<Template>> k = {
      // Walk
      {{"dir=forward", "walks {speed} forward"},
       {"dir=forward", "walks straight ahead"},
       {"dir=forward", "walks forward in a straight line"},
       {"dir=forward", "takes several steps forward"},
       {"dir=forward&speed=slowly", "walks forward slowly"},
       {"dir=forward&speed=quickly", "walks forward at a fast pace"},
       {"dir=left|right", "walks forward and turns {dir}"},
       {"dir=left|right", "walks in a curve to the {dir}"},
       {"dir=left|right", "walks forward while turning to the {dir}"},
       {"dir=left|right", "walks {speed} and gradually turns {dir}"},
       {"dir=circle", "walks in a circle"},
       {"dir=circle", "walks around in a circle"},
       {"dir=circle", "walks in a full circle"},
       {"dir=circle", "walks {speed} in a circle"},
       {"dir=back", "walks forward, turns around and walks back"},
       {"dir=back", "walks forward then turns around and comes back"},
       {"dir=back", "walks away, turns around and walks back"},
       {"dir=back", "walks forward and turns back"}},
      // Jog
      {{"", "jogs forward"},
       {"", "runs forward"},
       {"dir=forward", "jogs in a straight line"},
       {"dir=forward", "jogs straight ahead"},
       {"", "runs at a steady pace"},
       {"", "jogs at an easy pace"},
       {"dir=left|right", "jogs and turns {dir}"},
       {"dir=left|right", "runs in a curve to the {dir}"}},
      // TurnAround
      {{"amount=around", "turns around"},
       {"amount=around", "turns around in place"},
       {"amount=around", "turns around to the {dir}"},
       {"amount=around", "spins around to the {dir}"},
       {"amount=around", "turns around and faces the other way"},
       {"amount=quarter", "turns to the {dir}"},
       {"amount=quarter", "turns {dir}"},
       {"amount=quarter", "turns {dir} in place"},
       {"amount=quarter", "makes a quarter turn to the {dir}"},
       {"amount=quarter", "turns ninety degrees to the {dir}"}},
      // SitDown
      {{"", "sits down"},
       {"", "sits down on a chair"},
       {"", "sits down on a seat"},
       {"", "lowers {pos} body and sits down"},
       {"", "takes a seat"},
       {"", "bends {pos} knees and sits down on a chair"}},
      // StandUp
      {{"", "stands up"},
       {"", "stands up from a chair"},
       {"", "gets up from a seat"},
       {"", "rises from a chair"},
       {"", "gets up from the chair"},
       {"push=yes", "pushes on {pos} thighs and stands up"}},
      // PickUp
      {{"", "picks something up from the ground"},
       {"", "bends down and picks up an object"},
       {"", "picks up an object from the floor"},
       {"", "reaches down to pick something up"},
       {"", "bends over to pick something up"},
       {"side=left|right", "picks up something with {pos} {side} hand"},
       {"side=both", "picks up a box with both hands"},
       {"side=both", "lifts a box from the floor"}},
      // Wave
      {{"side=left|right", "waves {pos} {side} hand"},
       {"side=left|right", "waves hello with {pos} {side} hand"},
       {"side=left|right", "raises {pos} {side} hand and waves"},
       {"side=both", "waves both hands in the air"},
       {"side=both", "raises both arms and waves"},
       {"", "waves to someone"},
       {"", "waves hello"},
       {"", "greets someone with a wave"}},
      // Drink
      {{"", "drinks from a cup"},
       {"side=left|right", "drinks with {pos} {side} hand"},
       {"", "brings a cup to {pos} mouth and drinks"},
       {"", "drinks some water"},
       {"", "raises a glass to {pos} mouth and takes a sip"},
       {"", "takes a drink"},
       {"count=twice", "takes two sips from a cup"}},
      // PhoneCall
      {{"", "talks on the phone"},
       {"", "holds a phone to {pos} ear"},
       {"", "makes a phone call"},
       {"side=left|right", "answers the phone with {pos} {side} hand"},
       {"side=left|right", "holds a phone to {pos} {side} ear and talks"},
       {"", "is on a phone call"}},
      // ReachUp
      {{"", "reaches up"},
       {"", "reaches up for something high"},
       {"", "reaches for a high shelf"},
       {"side=left|right", "reaches up with {pos} {side} hand"},
       {"side=both", "reaches up with both hands"},
       {"toes=yes", "stands on {pos} toes and reaches up"},
       {"side=left|right", "raises {pos} arm high above {pos} head"}},
      // TieShoe
      {{"", "bends down to tie {pos} shoe"},
       {"", "ties {pos} {side} shoe"},
       {"", "crouches down and ties {pos} shoelaces"},
       {"", "bends over to tie {pos} shoelace"},
       {"", "reaches down to {pos} {side} foot and ties {pos} shoe"}},
      // Clap
      {{"", "claps {pos} hands"},
       {"", "claps"},
       {"", "applauds"},
       {"count=many", "claps {pos} hands several times"},
       {"", "claps {pos} hands together"},
       {"count=few", "claps a few times"}},
      // Jump
      {{"dir=up", "jumps up"},
       {"dir=up", "jumps in place"},
       {"dir=up", "jumps straight up"},
       {"dir=up", "does a vertical jump"},
       {"dir=forward", "jumps forward"},
       {"dir=forward", "leaps forward"},
       {"dir=forward", "jumps forward with both feet"},
       {"", "jumps once"},
       {"", "bends {pos} knees and jumps"}},
      // LookAround
      {{"", "looks around"},
       {"", "looks to the left and to the right"},
       {"", "turns {pos} head to look around"},
       {"", "looks around the room"},
       {"", "looks from side to side"},
       {"", "glances around"}},
      // ScratchHead
      {{"", "scratches {pos} head"},
       {"side=left|right", "scratches {pos} head with {pos} {side} hand"},
       {"", "scratches the top of {pos} head"},
       {"", "reaches up and scratches {pos} head"},
       {"", "scratches {pos} head as if confused"}},
      // CheckWatch
      {{"", "checks {pos} watch"},
       {"", "looks at {pos} watch"},
       {"side=left|right", "raises {pos} {side} wrist to check the time"},
       {"", "checks the time on {pos} watch"},
       {"", "glances at {pos} wristwatch"}},
      // SneezeCough
      {{"kind=sneeze", "sneezes"},
       {"kind=sneeze&cover=yes", "sneezes into {pos} hand"},
       {"kind=sneeze&cover=yes", "covers {pos} mouth and sneezes"},
       {"kind=sneeze", "sneezes loudly"},
       {"kind=cough", "coughs"},
       {"kind=cough&cover=yes", "coughs into {pos} hand"},
       {"kind=cough&cover=yes", "covers {pos} mouth and coughs several times"},
       {"kind=cough", "coughs repeatedly"}},
      // Staggering
      {{"", "staggers forward"},
       {"", "walks unsteadily"},
       {"", "stumbles around"},
       {"", "staggers as if drunk"},
       {"", "walks with unsteady steps"},
       {"", "sways and staggers"},
       {"", "loses {pos} balance and staggers"},
       {"hand=head", "staggers while holding {pos} head"}},
      // FallingDown
      {{"dir=forward", "falls forward onto the ground"},
       {"dir=forward", "trips and falls forward"},
       {"dir=forward", "falls down on {pos} face"},
       {"dir=backward", "falls backward"},
       {"dir=backward", "falls down onto {pos} back"},
       {"dir=backward", "falls backward onto the floor"},
       {"dir=backward", "loses {pos} balance and falls backward"},
       {"dir=sideways", "falls to the side"},
       {"dir=sideways", "falls over sideways"},
       {"dir=sideways", "falls sideways onto the ground"},
       {"dir=sideways", "falls to the {side}"},
       {"dir=down", "collapses to the ground"},
       {"dir=down", "collapses and falls down"},
       {"dir=down", "faints and collapses"},
       {"dir=knees", "falls to {pos} knees"},
       {"dir=knees", "falls down onto {pos} hands and knees"},
       {"dir=knees", "collapses onto {pos} knees"},
       {"dir=knees", "stumbles and falls onto {pos} knees and hands"},
       {"dir=knees", "falls forward onto {pos} knees"},
       {"", "falls down"},
       {"", "falls to the floor"},
       {"end=back|front|side", "falls down and lies on the ground"}},
      // Headache
      {{"", "holds {pos} head in pain"},
       {"", "has a headache"},
       {"side=left|right", "holds {pos} head with {pos} {side} hand"},
       {"side=both", "holds {pos} head with both hands"},
       {"spot=temples", "presses {pos} temples"},
       {"spot=forehead", "puts a hand on {pos} forehead"},
       {"", "lowers {pos} head and holds it in pain"}},
      // ChestPain
      {{"", "clutches {pos} chest in pain"},
       {"", "holds {pos} chest and hunches over"},
       {"", "has chest pain"},
       {"", "presses a hand to {pos} chest"},
       {"", "hunches forward holding {pos} chest"},
       {"side=both", "holds {pos} chest with both hands"}},
      // BackPain
      {{"", "holds {pos} lower back in pain"},
       {"", "has back pain"},
       {"side=both", "puts both hands on {pos} lower back"},
       {"", "rubs {pos} lower back"},
       {"pose=bent", "bends forward holding {pos} back"},
       {"pose=arch", "arches {pos} back and holds it"}},
      // NeckPain
      {{"", "rubs {pos} neck"},
       {"", "holds the back of {pos} neck"},
       {"", "has neck pain"},
       {"", "massages {pos} neck and tilts {pos} head"},
       {"", "rubs the back of {pos} neck in pain"},
       {"", "holds {pos} neck and rolls {pos} head"}},
      // NauseaVomiting
      {{"", "bends over and vomits"},
       {"", "feels sick and throws up"},
       {"", "bends forward as if to vomit"},
       {"", "leans forward and vomits"},
       {"hand=mouth", "holds {pos} mouth and bends over"},
       {"hand=stomach", "holds {pos} stomach and bends over"},
       {"", "feels nauseous and bends forward"}},
      // FanSelf
      {{"", "fans {self}"},
       {"side=left|right", "fans {self} with {pos} {side} hand"},
       {"", "waves a hand in front of {pos} face to cool down"},
       {"", "fans {pos} face"},
       {"", "fans {self} as if hot"}},
      // Yawn
      {{"", "yawns"},
       {"cover=yes", "yawns and covers {pos} mouth"},
       {"", "yawns tiredly"},
       {"", "tilts {pos} head back and yawns"},
       {"cover=yes", "covers {pos} mouth with {pos} hand and yawns"},
       {"", "opens {pos} mouth wide and yawns"}},
      // StretchOneself
      {{"pose=overhead", "stretches {pos} arms over {pos} head"},
       {"", "stretches"},
       {"pose=overhead", "raises both arms and stretches"},
       {"", "stretches {pos} whole body"},
       {"pose=out", "stretches {pos} arms out to the sides"},
       {"pose=out", "stretches {pos} arms and back"},
       {"", "stretches {self}"}},
      // BlowNose
      {{"", "blows {pos} nose"},
       {"", "blows {pos} nose into a tissue"},
       {"", "holds a tissue to {pos} nose and blows"},
       {"", "wipes and blows {pos} nose"},
       {"", "blows {pos} nose with both hands"}},
  };
  return k.at(static_cast<std::size_t>(a));
}

std::string slot(const Slots& s, const std::string& key) {
  const auto it = s.find(key);
  return it == s.end() ? std::string() : it->second;
}

bool condition_holds(const std::string& when, const Slots& slots) {
  if (when.empty()) return true;
  std::size_t start = 0;
  while (start <= when.size()) {
    const std::size_t amp = when.find('&', start);
    const std::string cond = when.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
    const std::size_t eq = cond.find('=');
    const std::string key = cond.substr(0, eq), values = "|" + cond.substr(eq + 1) + "|";
    if (values.find("|" + slot(slots, key) + "|") == std::string::npos) return false;
    if (amp == std::string::npos) break;
    start = amp + 1;
  }
  return true;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string collapse_spaces(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += ch;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string fill(const std::string& text, const Slots& slots, const std::string& pos,
                 const std::string& self) {
  std::string s = replace_all(text, "{pos}", pos);
  s = replace_all(s, "{self}", self);
  std::string side = slot(slots, "side");
  if (side != "left" && side != "right") side = "";
  s = replace_all(s, "{side}", side);
  s = replace_all(s, "{dir}", slot(slots, "dir"));
  s = replace_all(s, "{speed}", slot(slots, "speed"));
  return collapse_spaces(s);
}

struct Subject {
  std::string text, possessive, reflexive, pronoun;
};

Subject draw_subject(Rng& r) {
  const double u = r.uniform();
  const bool neutral_his = r.chance(0.5);
  if (u < 0.4) return {"a person", neutral_his ? "his" : "their", neutral_his ? "himself" : "themselves", ""};
  if (u < 0.55) return {"someone", neutral_his ? "his" : "their", neutral_his ? "himself" : "themselves", ""};
  if (u < 0.7) return {"a man", "his", "himself", "he"};
  if (u < 0.82) return {"a woman", "her", "herself", "she"};
  if (u < 0.96) return {"the person", neutral_his ? "his" : "their", neutral_his ? "himself" : "themselves", ""};
  return {"a human", "his", "himself", "he"};
}

std::string finish(std::string s, Rng& r) {
  if (r.chance(0.5) && !s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  if (r.chance(0.7)) s += ".";
  return s;
}

}  // namespace

std::vector<std::string> action_phrases(ActionId a, const Slots& slots, Rng& rng, int n,
                                        const std::string& possessive, const std::string& reflexive) {
  std::vector<std::string> pool;
  for (const auto& t : templates(a))
    if (condition_holds(t.when, slots)) {
      const std::string p = fill(t.text, slots, possessive, reflexive);
      if (std::find(pool.begin(), pool.end(), p) == pool.end()) pool.push_back(p);
    }
  // Fisher–Yates with our own generator (deterministic across standard libraries).
  for (std::size_t i = pool.size(); i > 1; --i) std::swap(pool[i - 1], pool[rng.index(static_cast<int>(i))]);
  if (static_cast<int>(pool.size()) > n) pool.resize(n);
  return pool;
}

std::vector<ClipCaption> clip_captions(const std::vector<CaptionSegment>& segs, Rng& r, int n_whole) {
  if (segs.empty()) throw Error("clip_captions: no segments");
  std::vector<ClipCaption> out;
  std::vector<std::string> seen;
  // Paraphrases must differ in their words, not only in case and punctuation.
  auto add = [&](const std::string& text, double a, double b) {
    ClipCaption c = make_caption(text, a, b);
    std::string key;
    for (const auto& t : c.tokens) key += t + " ";
    key += std::to_string(a) + "-" + std::to_string(b);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) return false;
    seen.push_back(key);
    out.push_back(std::move(c));
    return true;
  };
  // Single actions: distinct verb phrases for the paraphrases (drawn once, in random order).
  std::vector<std::string> single_pool;
  if (segs.size() == 1) single_pool = action_phrases(segs[0].action, segs[0].slots, r, 16, "{pos}", "{self}");
  const int whole = std::max(3, n_whole);
  for (int attempt = 0; static_cast<int>(out.size()) < whole && attempt < 40; ++attempt) {
    const Subject s = draw_subject(r);
    std::vector<std::string> vp;
    for (const auto& seg : segs) {
      const auto p = action_phrases(seg.action, seg.slots, r, 1, s.possessive, s.reflexive);
      vp.push_back(p.empty() ? std::string() : p[0]);
    }
    std::string text;
    if (vp.size() == 1) {
      std::string p = vp[0];
      if (!single_pool.empty()) {
        p = single_pool[static_cast<std::size_t>(attempt) % single_pool.size()];
        p = replace_all(replace_all(p, "{pos}", s.possessive), "{self}", s.reflexive);
      }
      text = s.text + " " + p;
    } else {
      const int pattern = r.index(s.pronoun.empty() ? 3 : 4);
      std::string head = s.text + " " + vp[0];
      for (std::size_t i = 1; i + 1 < vp.size(); ++i) head += ", " + vp[i];
      const std::string& last = vp.back();
      if (pattern == 0) text = head + " and then " + last;
      else if (pattern == 1) text = head + ", then " + last;
      else if (pattern == 2) text = head + " and " + last;
      else text = "first " + head + ", then " + s.pronoun + " " + last;
    }
    add(finish(text, r), 0.0, 0.0);
  }
  if (segs.size() > 1) {
    for (const auto& seg : segs) {
      const Subject s = draw_subject(r);
      for (const auto& p : action_phrases(seg.action, seg.slots, r, 1, s.possessive, s.reflexive))
        add(finish(s.text + " " + p, r), seg.start, seg.end);
    }
  }
  return out;
}

}  // namespace oad2d::synth
