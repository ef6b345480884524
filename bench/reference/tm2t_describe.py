#!/usr/bin/python3
"""Reference timing: TM2T's motion-token -> text transformer (EricGuo5513/TM2T), CPU, batch 1.

Our own driver; the model and its decoding loop are imported from a checkout of the TM2T
repository given with --repo (nothing of theirs is copied here). See bench/reference/README.md
for where each setting comes from (file:line in TM2T).

What is timed, per sentence: one call of TM2T's own greedy decoder
`TransformerV2.sample(src, sos, eos, max_steps=W, sample=False)` (networks/transformer.py:364),
i.e. the encoder over the source tokens, then W decoder steps, each of which re-runs the whole
decoder over the full prefix (1, 2, ..., W positions; no key/value cache) and projects every
position to the vocabulary before keeping the last one. eos is passed as -1 (an id that never
occurs) so that exactly W words are produced and the work is fixed. With --beam B > 0 the
repo's beam-search Translator (networks/translator.py:73, beam 2 in the published evaluation)
is timed instead, with the same no-eos trick (max_seq_len W+1, i.e. W decoder passes at batch B).

Random weights (their xavier init under torch.manual_seed(0)), eval mode, torch.no_grad().
Prints a description on stderr and one JSON line on stdout.

  /usr/bin/python3 bench/reference/tm2t_describe.py --repo /tmp/refs/TM2T [--threads 1]
      [--words 16] [--tokens 20] [--repeats 10] [--pad-to 55] [--beam 0]
"""
import argparse
import json
import os
import pickle
import statistics
import sys

import ref_common


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ref_common.add_common_args(p, 'checkout of github.com/EricGuo5513/TM2T')
    p.add_argument('--words', type=int, default=16, help='output words per sentence (exact, eos never ends it)')
    p.add_argument('--tokens', type=int, default=20, help='motion codes in the source sequence')
    p.add_argument('--repeats', type=int, default=10)
    p.add_argument('--warmup', type=int, default=2)
    p.add_argument('--pad-to', type=int, default=55,
                   help='source length after [start]+codes+[end]+pads, as TM2T\'s eval loader does '
                        '(max_motion_token 55); 0: no padding (codes+2 positions)')
    p.add_argument('--beam', type=int, default=0, help='0: greedy TransformerV2.sample; B>0: Translator beam B')
    p.add_argument('--enc-layers', type=int, default=4, help='published t2m model M2T_EL4_DL4_NH8_PS: 4')
    p.add_argument('--dec-layers', type=int, default=4, help='published t2m model M2T_EL4_DL4_NH8_PS: 4')
    p.add_argument('--no-proj-share', action='store_true',
                   help='untie the output projection (argparse default; the published model ties it)')
    return p.parse_args()


class _PlainUnpickler(pickle.Unpickler):
    """Loads only plain containers/strings/ints (the vocabulary pickles hold nothing else)."""

    def find_class(self, module, name):
        raise pickle.UnpicklingError('refusing to load %s.%s' % (module, name))


def text_vocab(repo):
    """Text vocabulary as train_m2t_transformer.py:65-75 derives it from glove/our_vab_*.

    WordVectorizer keys word2vec by the words list (utils/word_vectorizer.py:48-51), so its
    length is the number of distinct words; n_txt_vocab = len + 1, pad = len,
    sos/eos = word2idx['sos'/'eos']. Read without the GloVe vectors (our_vab_data.npy),
    which the model does not need.
    """
    with open(os.path.join(repo, 'glove', 'our_vab_words.pkl'), 'rb') as f:
        words = _PlainUnpickler(f).load()
    with open(os.path.join(repo, 'glove', 'our_vab_idx.pkl'), 'rb') as f:
        word2idx = _PlainUnpickler(f).load()
    n = len(set(words))
    return {'n_txt_vocab': n + 1, 'txt_pad_idx': n, 'txt_start_idx': word2idx['sos'],
            'txt_end_idx': word2idx['eos']}


def main():
    a = parse_args()
    torch, blas, repo = ref_common.start_torch(a)
    from networks.transformer import TransformerV2  # TM2T networks/transformer.py:317
    from networks.translator import Translator      # TM2T networks/translator.py:6

    codebook_size = 1024                   # options/base_options.py:57 (--codebook_size)
    n_mot_vocab = codebook_size + 3        # train_m2t_transformer.py:67-70
    mot_start, mot_end, mot_pad = codebook_size, codebook_size + 1, codebook_size + 2
    tv = text_vocab(repo)
    if a.words + 1 > 50:
        sys.exit('--words must be <= 49 (n_trg_position=50)')
    if a.pad_to and a.tokens + 2 > a.pad_to:
        sys.exit('--tokens + 2 must be <= --pad-to')

    cfg = dict(model='TransformerV2', n_src_vocab=n_mot_vocab, src_pad_idx=mot_pad,
               n_trg_vocab=tv['n_txt_vocab'], trg_pad_idx=tv['txt_pad_idx'],
               d_src_word_vec=512, d_trg_word_vec=512, d_model=512, d_inner=2048,
               n_enc_layers=a.enc_layers, n_dec_layers=a.dec_layers, n_head=8, d_k=64, d_v=64,
               dropout=0.1, n_src_position=100, n_trg_position=50,
               trg_emb_prj_weight_sharing=not a.no_proj_share)

    torch.manual_seed(0)
    # As train_m2t_transformer.py:89-96 / evaluate_m2t_transformer.py:50-57 build it.
    model = TransformerV2(cfg['n_src_vocab'], cfg['src_pad_idx'], cfg['n_trg_vocab'], cfg['trg_pad_idx'],
                          d_src_word_vec=cfg['d_src_word_vec'], d_trg_word_vec=cfg['d_trg_word_vec'],
                          d_model=cfg['d_model'], d_inner=cfg['d_inner'], n_enc_layers=cfg['n_enc_layers'],
                          n_dec_layers=cfg['n_dec_layers'], n_head=cfg['n_head'], d_k=cfg['d_k'], d_v=cfg['d_v'],
                          dropout=cfg['dropout'], n_src_position=cfg['n_src_position'],
                          n_trg_position=cfg['n_trg_position'],
                          trg_emb_prj_weight_sharing=cfg['trg_emb_prj_weight_sharing'])
    model.eval()
    n_params = sum(p.numel() for p in model.parameters())

    # Source as TM2T's loaders lay it out (data/dataset.py:635-638): start, codes, end, pads.
    codes = torch.randint(0, codebook_size, (a.tokens,)).tolist()
    src = [mot_start] + codes + [mot_end]
    if a.pad_to:
        src += [mot_pad] * (a.pad_to - len(src))
    src = torch.tensor([src], dtype=torch.long)

    sos, no_eos = tv['txt_start_idx'], -1
    if a.beam > 0:
        translator = Translator(model, beam_size=a.beam, max_seq_len=a.words + 1, src_pad_idx=mot_pad,
                                trg_pad_idx=tv['txt_pad_idx'], trg_sos_idx=sos, trg_eos_idx=no_eos)
        translator.eval()

        def describe():
            return translator.translate_sentence(src)
        what = 'Translator.translate_sentence (beam %d), networks/translator.py:73' % a.beam
    else:
        def describe():
            return model.sample(src, sos, no_eos, max_steps=a.words, sample=False, top_k=None)[0].tolist()
        what = 'TransformerV2.sample (greedy), networks/transformer.py:364'

    def encoder_only():
        mask = (src != mot_pad).unsqueeze(1)  # get_pad_mask_idx, networks/transformer.py:14
        return model.encoder(src, mask)

    with torch.no_grad():
        out = describe()
        assert len(out) == a.words + 1, (len(out), a.words)  # sos + exactly W words
        times, cpu = ref_common.time_calls(describe, a.warmup, a.repeats)
        enc_times, _ = ref_common.time_calls(encoder_only, 0, max(3, a.repeats))

    print('TM2T m2t: timed %s: encoder over %d source positions (%d codes%s), then %d decoder passes '
          'over prefixes of 1..%d positions (whole prefix recomputed each step, no KV cache), '
          'batch %s; %d repeats, median %.2f ms (min %.2f, max %.2f); torch %s, %d torch thread(s), %d OpenBLAS thread(s)'
          % (what, src.shape[1], a.tokens, ' + start/end + pads' if a.pad_to else ' + start/end', a.words,
             a.words, 1 if a.beam <= 0 else a.beam, a.repeats, statistics.median(times), min(times),
             max(times), torch.__version__, torch.get_num_threads(), blas), file=sys.stderr)
    cfg.update(words=a.words, tokens=a.tokens, src_len=int(src.shape[1]), beam=a.beam, batch=1,
               decoding='greedy TransformerV2.sample' if a.beam <= 0 else 'beam Translator',
               kv_cache=False, n_params=n_params, repeats=a.repeats, warmup=a.warmup,
               torch=torch.__version__)
    print(json.dumps({'reference': 'TM2T', 'commit': ref_common.repo_commit(repo, a.commit),
                      'ms_per_sentence': round(statistics.median(times), 3),
                      'ms_encoder': round(statistics.median(enc_times), 3),
                      'ms_min': round(min(times), 3),
                      'cpu_ms': round(statistics.median(cpu), 3),  # process CPU time: ~threads x ms when all cores busy
                      'threads': a.threads, 'torch_threads': torch.get_num_threads(), 'blas_threads': blas,
                      'config': cfg}))


if __name__ == '__main__':
    main()
