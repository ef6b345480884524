#!/usr/bin/python3
"""Reference timing: T2M-GPT's motion VQ-VAE tokenizer (Mael-zys/T2M-GPT), CPU, batch 1.

Our own driver; HumanVQVAE and its option parser are imported from a checkout of the T2M-GPT
repository given with --repo (nothing of theirs is copied here). See bench/reference/README.md
for where each setting comes from (file:line in T2M-GPT).

What is timed, per clip: one call of `HumanVQVAE.encode(x)` (models/vqvae.py:104 ->
VQVAE_251.encode, :48), x = one clip of F frames of 263-d (HumanML3D) features, batch 1:
the 1-D conv encoder (models/encdec.py:4) then the nearest-code search of QuantizeEMAReset.quantize
(models/quantize_cnn.py:81) -> F/4 code indices. Feature normalisation (done by their data
loader) is not included.

The model is built from their own argparse defaults (options/option_vq.py) with the architecture
flags of the README's VQ training command (--dataname t2m --nb-code 512 --down-t 2 --depth 3
--dilation-growth-rate 3 --vq-act relu --quantizer ema_reset), exactly as train_vq.py:72-82
builds it. Random weights (torch.manual_seed(0)); the EMA codebook buffer, zeros until training
initialises it, is filled with N(0,1) so the search is a real one. eval mode, torch.no_grad().
QuantizeEMAReset.reset_codebook allocates its codebook with .cuda() (models/quantize_cnn.py:18);
on a CPU-only torch this driver turns Tensor.cuda into a no-op while the model is constructed
(their files are not edited). Prints a description on stderr and one JSON line on stdout.

  /usr/bin/python3 bench/reference/t2mgpt_tokenize.py --repo /tmp/refs/T2M-GPT [--threads 1]
      [--frames 200] [--repeats 20]
"""
import argparse
import contextlib
import json
import os
import statistics
import sys

import ref_common

# The architecture flags of README.md's "VQ training" command (python3 train_vq.py ...).
README_VQ_FLAGS = ['--nb-code', '512', '--down-t', '2', '--depth', '3', '--dilation-growth-rate', '3',
                   '--dataname', 't2m', '--vq-act', 'relu', '--quantizer', 'ema_reset']


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ref_common.add_common_args(p, 'checkout of github.com/Mael-zys/T2M-GPT')
    p.add_argument('--frames', type=int, default=200, help='frames of 263-d features in the clip')
    p.add_argument('--repeats', type=int, default=20)
    p.add_argument('--warmup', type=int, default=3)
    return p.parse_args()


@contextlib.contextmanager
def cuda_calls_stay_on_cpu(torch):
    """Tensor.cuda() -> the tensor itself, only while their model is constructed on a CPU-only torch."""
    if torch.cuda.is_available():
        yield
        return
    saved = torch.Tensor.cuda
    torch.Tensor.cuda = lambda self, *args, **kwargs: self
    try:
        yield
    finally:
        torch.Tensor.cuda = saved


def their_options(repo):
    """T2M-GPT's own option parser (options/option_vq.py:3) run on the README's VQ flags."""
    from options import option_vq
    argv = sys.argv
    sys.argv = [os.path.join(repo, 'train_vq.py')] + README_VQ_FLAGS
    try:
        return option_vq.get_args_parser()
    finally:
        sys.argv = argv


def main():
    a = parse_args()
    torch, blas, repo = ref_common.start_torch(a)
    import models.vqvae as vqvae  # T2M-GPT models/vqvae.py
    args = their_options(repo)

    torch.manual_seed(0)
    with cuda_calls_stay_on_cpu(torch):
        # As train_vq.py:72-82 (and VQ_eval.py:46) build it.
        net = vqvae.HumanVQVAE(args, args.nb_code, args.code_dim, args.output_emb_width, args.down_t,
                               args.stride_t, args.width, args.depth, args.dilation_growth_rate,
                               args.vq_act, args.vq_norm)
    net.eval()
    quantizer = net.vqvae.quantizer
    with torch.no_grad():
        quantizer.codebook.normal_()
    n_params = sum(p.numel() for p in net.vqvae.encoder.parameters())
    dim = 251 if args.dataname == 'kit' else 263  # models/vqvae.py:24

    x = torch.randn(1, a.frames, dim)
    with torch.no_grad():
        idx = net.encode(x)
        times, cpu = ref_common.time_calls(lambda: net.encode(x), a.warmup, a.repeats)

    print('T2M-GPT VQ-VAE: timed HumanVQVAE.encode (models/vqvae.py:104) on one clip of %d x %d features, '
          'batch 1: conv encoder (%d params) + nearest of %d codes -> %d indices; %d repeats, median %.2f ms '
          '(min %.2f, max %.2f); torch %s, %d torch thread(s), %d OpenBLAS thread(s)'
          % (a.frames, dim, n_params, args.nb_code, idx.shape[1], a.repeats, statistics.median(times),
             min(times), max(times), torch.__version__, torch.get_num_threads(), blas), file=sys.stderr)
    cfg = dict(model='HumanVQVAE', dataname=args.dataname, input_dim=dim, nb_code=args.nb_code,
               code_dim=args.code_dim, output_emb_width=args.output_emb_width, down_t=args.down_t,
               stride_t=args.stride_t, width=args.width, depth=args.depth,
               dilation_growth_rate=args.dilation_growth_rate, vq_act=args.vq_act, vq_norm=args.vq_norm,
               quantizer=args.quantizer, frames=a.frames, codes_out=int(idx.shape[1]), batch=1,
               encoder_params=n_params, repeats=a.repeats, warmup=a.warmup, torch=torch.__version__)
    print(json.dumps({'reference': 'T2M-GPT', 'commit': ref_common.repo_commit(repo, a.commit),
                      'ms_per_clip': round(statistics.median(times), 3),
                      'ms_min': round(min(times), 3),
                      'cpu_ms': round(statistics.median(cpu), 3),  # process CPU time: ~threads x ms when all cores busy
                      'threads': a.threads, 'torch_threads': torch.get_num_threads(), 'blas_threads': blas,
                      'config': cfg}))


if __name__ == '__main__':
    main()
