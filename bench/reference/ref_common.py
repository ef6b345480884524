"""What both reference drivers (tm2t_describe.py, t2mgpt_tokenize.py) share: the common flags,
the two thread pools of Debian's torch, the checkout's commit and the timing loop."""
import os
import subprocess
import sys
import time


def add_common_args(p, repo_help):
    p.add_argument('--repo', required=True, help=repo_help)
    p.add_argument('--commit', default=None, help='commit of the checkout (default: git rev-parse HEAD in --repo)')
    p.add_argument('--threads', type=int, default=1, help='default for both pools below')
    p.add_argument('--torch-threads', type=int, default=None,
                   help="torch intra-op (OpenMP) threads (default --threads)")
    p.add_argument('--blas-threads', type=int, default=None,
                   help="OpenBLAS threads (default --threads); Debian's torch calls OpenBLAS (pthreads) for "
                        "GEMMs, a pool separate from torch's OpenMP one")


def repo_commit(repo, given):
    if given:
        return given
    try:
        return subprocess.run(['git', '-C', repo, 'rev-parse', 'HEAD'], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def start_torch(a):
    """Imports torch with both pools set from the flags; puts --repo first on sys.path.
    Returns (torch, the OpenBLAS thread count, the repo's absolute path)."""
    intra = a.torch_threads or a.threads
    blas = a.blas_threads or a.threads
    # Before torch loads. Debian's python3-torch is built with BLAS_INFO=generic and runs GEMMs in
    # OpenBLAS (openblas-pthread), whose thread count torch.set_num_threads does not set.
    os.environ['OMP_NUM_THREADS'] = os.environ['MKL_NUM_THREADS'] = str(intra)
    os.environ['OPENBLAS_NUM_THREADS'] = str(blas)
    import torch
    torch.set_num_threads(intra)
    repo = os.path.abspath(a.repo)
    sys.path.insert(0, repo)
    return torch, blas, repo


def time_calls(fn, warmup, repeats):
    """Wall and process-CPU milliseconds of `repeats` calls of fn() after `warmup` untimed ones."""
    for _ in range(warmup):
        fn()
    times, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    return times, cpu
